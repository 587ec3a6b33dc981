// The campaign's options: --randomize, --shard and --compare parsed and checked.
#include "app/campaign.h"
#include "app/campaign_detail.h"
#include "app/run_summary.h"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <charconv>
#include <chrono>
#include <climits>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <set>
#include <sstream>
#include <thread>

#include "app/interrupt.h"
#include "app/scenario.h"

namespace sag::app {

using namespace campaign_detail;

RandomizeSpec parseRandomize(const std::string& arg) {
  const std::string where = "--randomize " + arg + ": ";
  RandomizeSpec s;
  s.text = arg;
  const auto eq = arg.find('=');
  if (eq == std::string::npos || eq == 0) throw InputError(where + "expected KEY=LO:HI (or KEY[i]=LO:HI)");
  std::string lhs = arg.substr(0, eq);
  const std::string rhs = arg.substr(eq + 1);
  const auto open = lhs.find('[');
  if (open != std::string::npos) {
    if (lhs.back() != ']' || open == 0) throw InputError(where + "expected KEY[i] with i an integer >= 0");
    const std::string idx = lhs.substr(open + 1, lhs.size() - open - 2);
    if (idx.empty() || idx.size() > 6 || !std::all_of(idx.begin(), idx.end(), ::isdigit)) {
      throw InputError(where + "expected KEY[i] with i an integer >= 0, got index '" + idx + "'");
    }
    s.index = std::stoi(idx);
    lhs = lhs.substr(0, open);
  }
  s.key = lhs;
  const auto colon = rhs.find(':');
  if (colon == std::string::npos || rhs.find(':', colon + 1) != std::string::npos) {
    throw InputError(where + "expected a range LO:HI after '=', got '" + rhs + "'");
  }
  const std::string lo = rhs.substr(0, colon), hi = rhs.substr(colon + 1);
  if (!parseNumber(lo, s.lo)) throw InputError(where + "LO: expected a finite number, got '" + lo + "'");
  if (!parseNumber(hi, s.hi)) throw InputError(where + "HI: expected a finite number, got '" + hi + "'");
  if (!(s.lo < s.hi)) {
    throw InputError(where + "empty or inverted range: expected LO < HI, got " + lo + ":" + hi);
  }
  return s;
}

void checkRandomize(RandomizeSpec& s, const Config& c) {
  const std::string where = "--randomize " + s.text + ": ";
  if (!c.has(s.key)) {
    throw InputError(where + "unknown key '" + s.key + "' (every key is listed in config/defaults.yaml)");
  }
  const YAML::Node& n = c.getNode(s.key);
  if (s.index >= 0) {
    if (!n.IsSequence() || !std::all_of(n.begin(), n.end(), [](const YAML::Node& e) { return isNumberScalar(e); })) {
      throw InputError(where + "key '" + s.key + "' is not a list of numbers, so it has no element [" +
                       std::to_string(s.index) + "]");
    }
    if (s.index >= static_cast<int>(n.size())) {
      throw InputError(where + "index " + std::to_string(s.index) + " out of range: '" + s.key + "' has " +
                       std::to_string(n.size()) + " elements (0.." + std::to_string(int(n.size()) - 1) + ")");
    }
    s.integer = isIntegerScalar(n[s.index]);
  } else {
    if (n.IsSequence()) {
      throw InputError(where + "key '" + s.key + "' is a list of " + std::to_string(n.size()) +
                       " values: randomise one element as " + s.key + "[i]=LO:HI");
    }
    if (!isNumberScalar(n)) {
      throw InputError(where + "key '" + s.key + "' is not a number (its value is '" +
                       (n.IsScalar() ? n.Scalar() : std::string("a mapping")) + "')");
    }
    s.integer = isIntegerScalar(n);
  }
  if (s.integer && std::ceil(s.lo) > std::floor(s.hi)) {
    throw InputError(where + "key '" + s.name() + "' is an integer and no integer lies in [" + numberText(s.lo) +
                     ", " + numberText(s.hi) + "]");
  }
}

ShardSpec parseShard(const std::string& arg) {
  const std::string where = "--shard " + arg + ": ";
  const auto slash = arg.find('/');
  auto integer = [&](const std::string& t, const char* what) {
    if (t.empty() || t.size() > 9 || !std::all_of(t.begin(), t.end(), ::isdigit)) {
      throw InputError(where + "expected I/K with integers 0 <= I < K, got " + what + " '" + t + "'");
    }
    return std::stoi(t);
  };
  if (slash == std::string::npos) throw InputError(where + "expected I/K (shard I of K, 0 <= I < K)");
  ShardSpec s;
  s.index = integer(arg.substr(0, slash), "I");
  s.count = integer(arg.substr(slash + 1), "K");
  if (s.count < 1) throw InputError(where + "expected K >= 1 shards, got " + std::to_string(s.count));
  if (s.index >= s.count) {
    throw InputError(where + "expected I in 0.." + std::to_string(s.count - 1) + ", got " + std::to_string(s.index));
  }
  return s;
}

std::string CompareSpec::canonical() const {
  std::string t = key + "=";
  for (size_t i = 0; i < values.size(); ++i) t += (i ? "," : "") + values[i];
  return t;
}

CompareSpec parseCompare(const std::string& arg) {
  const std::string where = "--compare " + arg + ": ";
  const std::string expected = "expected KEY=V1,V2,... (one documented key, at least 2 distinct values)";
  CompareSpec c;
  c.text = arg;
  const auto eq = arg.find('=');
  if (eq == std::string::npos || eq == 0) throw InputError(where + expected);
  c.key = arg.substr(0, eq);
  if (c.key.find_first_of(" \t[],") != std::string::npos) throw InputError(where + expected + ", got the key '" + c.key + "'");
  const std::string rhs = arg.substr(eq + 1);
  auto trim = [](std::string v) {
    const auto a = v.find_first_not_of(" \t"), b = v.find_last_not_of(" \t");
    return a == std::string::npos ? std::string() : v.substr(a, b - a + 1);
  };
  if (trim(rhs).empty()) throw InputError(where + "empty value list: " + expected);
  // Split on the commas outside [...] and {...} (a list value such as [1,2,3] is one value).
  std::vector<std::string> parts;
  std::string cur;
  int depth = 0;
  for (char ch : rhs) {
    if (ch == '[' || ch == '{') ++depth;
    if (ch == ']' || ch == '}') --depth;
    if (ch == ',' && depth == 0) {
      parts.push_back(cur);
      cur.clear();
    } else {
      cur += ch;
    }
  }
  parts.push_back(cur);
  if (depth != 0) throw InputError(where + "unbalanced brackets in the values: " + expected);
  std::set<std::string> seen;
  for (size_t i = 0; i < parts.size(); ++i) {
    const std::string v = trim(parts[i]);
    if (v.empty()) throw InputError(where + "value " + std::to_string(i + 1) + " is empty: " + expected);
    if (!seen.insert(v).second) throw InputError(where + "the value '" + v + "' is given twice: " + expected);
    c.values.push_back(v);
  }
  if (c.values.size() < 2) {
    throw InputError(where + "only one value ('" + c.values[0] + "'): " + expected +
                     " (for a single configuration use --set " + c.key + "=" + c.values[0] + ")");
  }
  return c;
}

std::string compareDirName(const std::string& key, const std::string& value) {
  std::string d = key + "=" + value;
  for (char& ch : d) {
    if (!std::isalnum(static_cast<unsigned char>(ch)) && std::strchr("._=+-", ch) == nullptr) ch = '_';
  }
  if (d.size() > 80) d.resize(80);
  return d;
}


}  // namespace sag::app
