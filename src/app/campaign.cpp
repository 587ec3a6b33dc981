#include "app/campaign.h"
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

extern char** environ;

namespace sag::app {
namespace fs = std::filesystem;
using ojson = nlohmann::ordered_json;

namespace {

bool parseNumber(const std::string& s, double& out) {
  if (s.empty()) return false;
  char* end = nullptr;
  out = std::strtod(s.c_str(), &end);
  return end == s.c_str() + s.size() && std::isfinite(out);
}

bool isIntegerScalar(const YAML::Node& n) {
  if (!n.IsScalar()) return false;
  const std::string& s = n.Scalar();
  if (s.find_first_of(".eE") != std::string::npos) return false;
  try {
    (void)n.as<long long>();
    return true;
  } catch (const YAML::Exception&) {
    return false;
  }
}

bool isNumberScalar(const YAML::Node& n) {
  if (!n.IsScalar()) return false;
  try {
    return std::isfinite(n.as<double>());
  } catch (const YAML::Exception&) {
    return false;
  }
}

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

// The --set arguments of the randomised keys for one trial: a scalar as KEY=v, the elements of one list
// key gathered into one KEY=[...] (the list's other elements keep the scenario's values).
std::vector<std::string> randomSets(const std::vector<RandomizeSpec>& specs, const std::vector<double>& values,
                                    const Config& base) {
  std::vector<std::string> out;
  std::vector<std::string> keys;  // in order of first appearance
  for (const auto& s : specs) {
    if (std::find(keys.begin(), keys.end(), s.key) == keys.end()) keys.push_back(s.key);
  }
  for (const auto& key : keys) {
    std::vector<std::string> list;  // element texts, if a list key
    std::string scalar;
    bool is_list = false;
    for (size_t k = 0; k < specs.size(); ++k) {
      if (specs[k].key != key) continue;
      const std::string v = specs[k].integer ? std::to_string(static_cast<long long>(values[k]))
                                             : numberText(values[k]);
      if (specs[k].index < 0) {
        scalar = v;
        continue;
      }
      if (!is_list) {
        is_list = true;
        for (const auto& e : base.getNode(key)) list.push_back(e.Scalar());
      }
      list[specs[k].index] = v;
    }
    if (!is_list) {
      out.push_back(key + "=" + scalar);
      continue;
    }
    std::string text = key + "=[";
    for (size_t i = 0; i < list.size(); ++i) text += (i ? "," : "") + list[i];
    out.push_back(text + "]");
  }
  return out;
}

constexpr std::uint64_t kFnvOffset = 1469598103934665603ull;
std::uint64_t fnv1a(const char* p, size_t n, std::uint64_t h = kFnvOffset) {  // FNV-1a 64
  for (size_t i = 0; i < n; ++i) {
    h ^= static_cast<unsigned char>(p[i]);
    h *= 1099511628211ull;
  }
  return h;
}

std::string hex16(std::uint64_t h) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

std::string trialDir(int index) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "trial-%04d", index);
  return buf;
}

std::string selfExe() {
  std::error_code ec;
  const auto p = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string("sag") : p.string();
}

// Numbers of a summary's metrics, nested objects as a.b, lists of numbers as a[i] (booleans, strings and
// lists of objects are left out).
void flattenMetrics(const nlohmann::json& j, const std::string& prefix, ojson& out) {
  if (j.is_number()) {
    out[prefix] = j.get<double>();
  } else if (j.is_object()) {
    for (const auto& [k, v] : j.items()) flattenMetrics(v, prefix.empty() ? k : prefix + "." + k, out);
  } else if (j.is_array()) {
    if (!std::all_of(j.begin(), j.end(), [](const auto& e) { return e.is_number(); })) return;
    for (size_t i = 0; i < j.size(); ++i) flattenMetrics(j[i], prefix + "[" + std::to_string(i) + "]", out);
  }
}

std::string lastLine(const fs::path& file) {
  std::ifstream in(file);
  std::string line, last;
  while (std::getline(in, line)) {
    if (!line.empty()) last = line;
  }
  if (last.size() > 300) last = last.substr(0, 300) + "...";
  return last;
}

// The record of a finished trial, from its exit status and its run folder.
ojson trialRecord(const TrialPlan& t, const std::vector<RandomizeSpec>& specs, const std::string& config,
                  const std::string& rerun, const fs::path& dir, int status, bool spawned,
                  const std::string& spawn_error, double wall) {
  ojson r;
  r["index"] = t.index;
  r["seed"] = t.seed;
  r["dir"] = t.dir;
  if (t.config >= 0) {  // --compare: the configuration (its index in the campaign's and its KEY=Vc)
    r["config_index"] = t.config;
    r["config"] = config;
  }
  ojson values = ojson::object();
  for (size_t k = 0; k < specs.size(); ++k) values[specs[k].name()] = t.values[k];
  r["values"] = values;
  r["rerun"] = rerun;
  r["exit_code"] = nullptr;
  r["wall_time_s"] = wall;
  r["sim_time_s"] = nullptr;
  std::string failure;
  bool exited = false;
  int code = -1;
  if (!spawned) {
    failure = "could not start: " + spawn_error;
  } else if (WIFSIGNALED(status)) {
    const int sig = WTERMSIG(status);
    r["signal"] = sig;
    failure = "crashed: signal " + std::to_string(sig) + " (" + strsignal(sig) + ")";
    if (sig == SIGINT || sig == SIGTERM) r["interrupted"] = true;  // stopped before its handler was installed
  } else if (WIFEXITED(status)) {
    exited = true;
    code = WEXITSTATUS(status);
    r["exit_code"] = code;
  } else {
    failure = "crashed: unknown wait status " + std::to_string(status);
  }
  RunSummary summary;
  bool have_summary = false;
  if (exited) {
    std::ifstream in(dir / "summary.json");
    if (in) {
      try {
        const nlohmann::json j = nlohmann::json::parse(in);
        have_summary = j.is_object();
        if (have_summary) j.get_to(summary);
      } catch (const nlohmann::json::exception&) {
        have_summary = false;
        failure = "unreadable summary.json (exit " + std::to_string(code) + ")";
      }
    } else {
      failure = "no summary.json (exit " + std::to_string(code) + ")";
    }
  }
  bool success = false;
  ojson metrics = ojson::object();
  if (have_summary) {
    success = code == 0 && summary.success;
    r["sim_time_s"] = summary.sim_time_s;
    flattenMetrics(summary.metrics, "", metrics);
    if (!success) {
      const std::string behaviour = summary.behaviour ? summary.behaviour->failure : "";
      std::string failed_checks;
      for (const auto& [k, v] : summary.checks) {
        if (!v) failed_checks += (failed_checks.empty() ? "" : ", ") + k;
      }
      if (summary.interrupted) {  // SIGINT/SIGTERM: `sag run` stopped and wrote its folder
        r["interrupted"] = true;
        failure = "interrupted: " + (summary.signal.empty() ? std::string("signal") : summary.signal) + " at t = " +
                  fmt("%.2f", summary.sim_time_s) + " s";
      } else if (summary.error) {  // exit 3: an exception in the run
        failure = "internal error: " + *summary.error;
      } else if (!summary.fall_reason.empty()) failure = summary.fall_reason;
      else if (!behaviour.empty()) failure = behaviour;
      else if (!failed_checks.empty()) failure = "checks failed: " + failed_checks;
      else if (summary.mujoco_warnings > 0) failure = "MuJoCo warnings";
      else failure = "failed (exit " + std::to_string(code) + ")";
    }
  }
  if (!success && spawned && !lastLine(dir / "run.log").empty() && !have_summary) {
    r["log_tail"] = lastLine(dir / "run.log");
  }
  r["success"] = success;
  r["failure"] = failure;
  r["metrics"] = metrics;
  return r;
}

std::string etaText(double s) {
  if (s < 90) return std::to_string(static_cast<int>(std::lround(s))) + " s";
  return std::to_string(static_cast<int>(std::lround(s / 60))) + " m";
}

// campaign.json's "compare": the key, the values (the first is the baseline), their --set and folders.
ojson compareJson(const CampaignPlan& plan) {
  ojson values = ojson::array(), sets = ojson::array(), dirs = ojson::array();
  for (const auto& cc : plan.configs) {
    values.push_back(cc.value);
    sets.push_back(cc.set);
    dirs.push_back(cc.dir);
  }
  return {{"key", plan.compare_key}, {"values", values}, {"sets", sets}, {"dirs", dirs}, {"baseline", values[0]}};
}

// The results part of campaign.json from the trials (in index order; with --compare index, then configuration):
// without --compare the statistics, wall times and trials as before; with it (c["compare"] set) the totals, one
// block per configuration (a single campaign's statistics and its trials) and the paired comparison.
// slot_time: the job slots' time (J x total wall time) for the parallel efficiency.
// resumed_wall: the wall time of the trials kept by --resume (run before this campaign's clock started).
void addResults(ojson& c, std::vector<ojson> trials, double total_wall, double slot_time, double resumed_wall = 0) {
  if (!c.contains("compare")) {
    ojson tl = ojson::array();
    for (auto& t : trials) tl.push_back(std::move(t));
    const ojson stats = campaignStatistics(tl);
    for (const auto& [k, v] : stats.items()) c[k] = v;
    c["total_wall_time_s"] = total_wall;
    c["parallel_efficiency"] =
        slot_time > 0 ? (c["trial_wall_time_sum_s"].get<double>() - resumed_wall) / slot_time : 0.0;
    c["trials"] = tl;
    return;
  }
  const ojson cmp = c["compare"];  // a copy: adding keys to c (an ordered_json, a vector) moves its elements
  const size_t n_configs = cmp["values"].size();
  std::vector<ojson> per(n_configs, ojson::array());
  double wall_sum = 0;
  for (auto& t : trials) {
    if (t.contains("wall_time_s") && t["wall_time_s"].is_number()) wall_sum += t["wall_time_s"].get<double>();
    per.at(t["config_index"].get<size_t>()).push_back(std::move(t));
  }
  c["completed_trials"] = trials.size();
  c["trial_wall_time_sum_s"] = wall_sum;
  c["total_wall_time_s"] = total_wall;
  c["parallel_efficiency"] = slot_time > 0 ? (wall_sum - resumed_wall) / slot_time : 0.0;
  ojson configs = ojson::array();
  for (size_t k = 0; k < n_configs; ++k) {
    ojson b;
    b["value"] = cmp["values"][k];
    b["set"] = cmp["sets"][k];
    b["dir"] = cmp["dirs"][k];
    const ojson stats = campaignStatistics(per[k]);
    for (const auto& [key, v] : stats.items()) b[key] = v;
    b["trials"] = std::move(per[k]);
    configs.push_back(std::move(b));
  }
  const ojson paired = pairedComparison(configs);
  c["configurations"] = std::move(configs);
  c["paired"] = paired;
}

void writeOutputs(const fs::path& out, const ojson& campaign) {
  std::ofstream(out / "campaign.json") << campaign.dump(2) << "\n";
  std::ofstream(out / "campaign.md") << campaignMarkdown(campaign);
}

ojson loadCampaignJson(const std::string& dir) {
  const fs::path p = fs::path(dir) / "campaign.json";
  std::ifstream in(p);
  if (!in) throw InputError(dir + ": no campaign.json (expected the --out folder of a `sag campaign --shard` run)");
  try {
    ojson j;
    in >> j;
    if (!j.is_object() || !j.contains("campaign_id") || !(j.contains("trials") || j.contains("configurations")) ||
        !j.contains("shard")) {
      throw InputError(p.string() + ": expected campaign_id, shard and trials (a `sag campaign` output)");
    }
    return j;
  } catch (const nlohmann::json::exception& e) {
    throw InputError(p.string() + ": malformed JSON: " + e.what());
  }
}

}  // namespace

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

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const double h = std::clamp(p, 0.0, 1.0) * static_cast<double>(v.size() - 1);
  const size_t i = static_cast<size_t>(std::floor(h));
  if (i + 1 >= v.size()) return v.back();
  return v[i] + (h - static_cast<double>(i)) * (v[i + 1] - v[i]);
}

Interval wilsonInterval(int successes, int n, double z) {
  if (n <= 0) return {0, 1};
  const double p = static_cast<double>(successes) / n, z2 = z * z;
  const double denom = 1 + z2 / n;
  const double centre = (p + z2 / (2.0 * n)) / denom;
  const double half = z / denom * std::sqrt(p * (1 - p) / n + z2 / (4.0 * n * n));
  return {std::max(0.0, centre - half), std::min(1.0, centre + half)};
}

std::vector<double> drawTrial(const std::vector<RandomizeSpec>& specs, std::int64_t seed, int trial) {
  const auto u = static_cast<std::uint64_t>(seed);
  std::seed_seq seq{static_cast<std::uint32_t>(u), static_cast<std::uint32_t>(u >> 32),
                    static_cast<std::uint32_t>(trial)};
  std::mt19937_64 gen(seq);
  std::vector<double> out;
  for (const auto& s : specs) {
    if (s.integer) {
      const auto a = static_cast<long long>(std::ceil(s.lo)), b = static_cast<long long>(std::floor(s.hi));
      out.push_back(static_cast<double>(a + static_cast<long long>(gen() % static_cast<std::uint64_t>(b - a + 1))));
      continue;
    }
    const double x = static_cast<double>(gen() >> 11) * 0x1.0p-53;  // [0, 1), the same on every platform
    double v = s.lo + (s.hi - s.lo) * x;
    // 9 significant digits are plenty for a draw and keep the --set values readable.
    double r = 0;
    if (parseNumber(fmt("%.9g", v), r) && r >= s.lo && r <= s.hi) v = r;
    out.push_back(v);
  }
  return out;
}

std::string campaignId(const std::string& scenario, int trials, std::int64_t seed,
                       const std::vector<std::string>& randomize, const std::vector<std::string>& sets,
                       const std::string& compare) {
  std::string text = "scenario=" + scenario + "\ntrials=" + std::to_string(trials) + "\nseed=" + std::to_string(seed);
  for (const auto& r : randomize) text += "\nrandomize=" + r;
  for (const auto& s : sets) text += "\nset=" + s;
  if (!compare.empty()) text += "\ncompare=" + compare;  // absent without --compare: the ids stay as they were
  return hex16(fnv1a(text.data(), text.size()));
}

std::string fileFingerprint(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return "";
  std::uint64_t h = kFnvOffset;
  std::vector<char> buf(1 << 16);
  while (in.read(buf.data(), static_cast<std::streamsize>(buf.size())) || in.gcount() > 0) {
    h = fnv1a(buf.data(), static_cast<size_t>(in.gcount()), h);
  }
  return hex16(h);
}

std::string shellQuote(const std::string& s) {
  if (!s.empty() && s.find_first_not_of("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789_./=:,+-@%") ==
                        std::string::npos) {
    return s;
  }
  std::string out = "'";
  for (char ch : s) out += ch == '\'' ? std::string("'\\''") : std::string(1, ch);
  return out + "'";
}

std::string rerunCommand(const std::string& sag, const std::string& scenario, const TrialPlan& t) {
  std::string cmd = shellQuote(sag) + " run " + shellQuote(scenario) + " --seed " + std::to_string(t.seed);
  for (const auto& s : t.sets) cmd += " --set " + shellQuote(s);
  return cmd;
}

CampaignPlan planCampaign(const CampaignOptions& o) {
  if (o.trials < 1) throw InputError("--trials: expected an integer >= 1, got " + std::to_string(o.trials));
  if (o.jobs < 0) throw InputError("--jobs: expected an integer >= 1, got " + std::to_string(o.jobs));
  if (o.out_dir.empty()) throw InputError("--out: expected the campaign's folder");
  CampaignPlan plan;
  plan.scenario = o.scenario;
  plan.trials = o.trials;
  plan.sets = o.sets;
  if (!o.shard.empty()) plan.shard = parseShard(o.shard);
  const Scenario base = loadScenario(o.scenario, o.sets);  // names the key of a bad --set
  plan.seed = o.seed >= 0 ? o.seed : base.config.getInt("scenario.seed");
  if (o.seed < -1) throw InputError("--seed: expected an integer >= 0, got " + std::to_string(o.seed));
  if (plan.seed + o.trials - 1 > INT_MAX) {
    throw InputError("--seed: S + N - 1 = " + std::to_string(plan.seed + o.trials - 1) +
                     " exceeds the largest seed " + std::to_string(INT_MAX));
  }
  std::set<std::string> names;
  for (const auto& arg : o.randomize) {
    RandomizeSpec s = parseRandomize(arg);
    checkRandomize(s, base.config);
    if (!names.insert(s.name()).second) throw InputError("--randomize " + arg + ": '" + s.name() + "' is randomised twice");
    plan.randomize.push_back(s);
  }
  // --compare: a documented key (as --set checks it), each value one the scenario accepts.
  CompareSpec compare;
  if (!o.compare.empty()) {
    compare = parseCompare(o.compare);
    const std::string where = "--compare " + o.compare + ": ";
    if (!base.config.has(compare.key)) {
      throw InputError(where + "unknown key '" + compare.key +
                       "' (expected a documented key, as --set takes it: config/defaults.yaml)");
    }
    if (compare.key == "scenario.seed") {  // `sag run --seed` would override it in every trial
      throw InputError(where + "trial i has seed S + i in every configuration: compare another key (for other "
                       "seeds, another --seed)");
    }
    for (const auto& s : plan.randomize) {
      if (s.key == compare.key) {
        throw InputError(where + "'" + compare.key + "' is also randomised (--randomize " + s.text +
                         "): compare a key that is not randomised");
      }
    }
    plan.compare_key = compare.key;
    std::set<std::string> dirs;
    for (const auto& v : compare.values) {
      CompareConfig cc;
      cc.value = v;
      cc.set = compare.key + "=" + v;
      auto sets = o.sets;
      sets.push_back(cc.set);
      try {
        (void)loadScenario(o.scenario, sets);
      } catch (const InputError& e) {
        throw InputError(where + "the scenario rejects " + cc.set + ": " + e.what());
      }
      cc.dir = compareDirName(compare.key, v);
      for (int k = 2; !dirs.insert(cc.dir).second; ++k) cc.dir = compareDirName(compare.key, v) + "-" + std::to_string(k);
      plan.configs.push_back(cc);
    }
  }
  // The --set arguments of configuration c (-1: none): the campaign's, then the compare KEY=Vc.
  auto configSets = [&](int c) {
    auto sets = o.sets;
    if (c >= 0) sets.push_back(plan.configs[c].set);
    return sets;
  };
  const int n_configs = plan.configs.empty() ? 1 : static_cast<int>(plan.configs.size());
  const int first_config = plan.configs.empty() ? -1 : 0;
  // Each range's ends must be values the scenario accepts (e.g. a probability in [0, 1]), in every configuration.
  for (const auto& s : plan.randomize) {
    for (double end : {s.integer ? std::ceil(s.lo) : s.lo, s.integer ? std::floor(s.hi) : s.hi}) {
      for (int c = first_config; c < first_config + n_configs; ++c) {
        // The other specs keep the scenario's value: set only this one.
        std::vector<RandomizeSpec> one{s};
        auto sets = configSets(c);
        for (const auto& a : randomSets(one, {end}, base.config)) sets.push_back(a);
        try {
          (void)loadScenario(o.scenario, sets);
        } catch (const InputError& e) {
          throw InputError("--randomize " + s.text + ": the scenario rejects " + s.name() + " = " + numberText(end) +
                           (c >= 0 ? " with --compare's " + plan.configs[c].set : std::string()) + ": " + e.what());
        }
      }
    }
  }
  plan.id = campaignId(o.scenario, o.trials, plan.seed, o.randomize, o.sets,
                       plan.configs.empty() ? std::string() : compare.canonical());
  for (int i = 0; i < o.trials; ++i) {
    const std::vector<double> values = drawTrial(plan.randomize, plan.seed, i);
    const auto random_sets = randomSets(plan.randomize, values, base.config);
    for (int c = first_config; c < first_config + n_configs; ++c) {
      TrialPlan t;
      t.index = i;
      t.seed = plan.seed + i;
      t.values = values;
      t.sets = configSets(c);
      for (const auto& a : random_sets) t.sets.push_back(a);
      t.dir = c >= 0 ? plan.configs[c].dir + "/" + trialDir(i) : trialDir(i);
      t.config = c;
      plan.all.push_back(t);
    }
  }
  return plan;
}

ojson campaignStatistics(const ojson& trials) {
  int n = 0, ok = 0;
  double wall_sum = 0;
  std::map<std::string, std::vector<double>> metrics;
  std::map<std::string, int> reasons;
  for (const auto& t : trials) {
    ++n;
    if (t.value("success", false)) ++ok;
    else reasons[t.value("failure", std::string("unknown"))]++;
    if (t.contains("wall_time_s") && t["wall_time_s"].is_number()) wall_sum += t["wall_time_s"].get<double>();
    if (t.contains("metrics")) {
      for (const auto& [k, v] : t["metrics"].items()) {
        if (v.is_number()) metrics[k].push_back(v.get<double>());
      }
    }
  }
  ojson s;
  s["completed_trials"] = n;
  s["successes"] = ok;
  s["success_rate"] = n > 0 ? ojson(static_cast<double>(ok) / n) : ojson(nullptr);
  const Interval ci = wilsonInterval(ok, n);
  s["success_rate_ci95"] = {ci.lo, ci.hi};
  s["success_rate_ci95_method"] = "Wilson score interval, z = 1.96";
  ojson m = ojson::object();
  for (const auto& [k, v] : metrics) {
    double sum = 0;
    for (double x : v) sum += x;
    m[k] = {{"n", v.size()}, {"mean", sum / static_cast<double>(v.size())}, {"p50", percentile(v, 0.5)},
            {"p95", percentile(v, 0.95)}};
  }
  s["metrics"] = m;
  std::vector<std::pair<std::string, int>> rs(reasons.begin(), reasons.end());
  std::stable_sort(rs.begin(), rs.end(), [](const auto& a, const auto& b) { return a.second > b.second; });
  ojson fr = ojson::object();
  for (const auto& [k, c] : rs) fr[k] = c;
  s["failure_reasons"] = fr;
  s["trial_wall_time_sum_s"] = wall_sum;
  return s;
}

ojson pairedComparison(const ojson& configs) {
  ojson out = ojson::array();
  if (configs.size() < 2) return out;
  auto byIndex = [](const ojson& block) {
    std::map<int, const ojson*> m;
    for (const auto& t : block["trials"]) m[t["index"].get<int>()] = &t;
    return m;
  };
  const auto base = byIndex(configs[0]);
  for (size_t k = 1; k < configs.size(); ++k) {
    const auto other = byIndex(configs[k]);
    int n = 0, both = 0, neither = 0, only_base = 0, only_other = 0;
    struct Acc {
      int n = 0, higher = 0, lower = 0, equal = 0;
      double sum = 0;
    };
    std::map<std::string, Acc> acc;
    for (const auto& [i, b] : base) {
      const auto it = other.find(i);
      if (it == other.end()) continue;
      const ojson& o = *it->second;
      ++n;
      const bool sb = b->value("success", false), so = o.value("success", false);
      if (sb && so) ++both;
      else if (!sb && !so) ++neither;
      else if (sb) ++only_base;
      else ++only_other;
      if (!b->contains("metrics") || !o.contains("metrics")) continue;
      for (const auto& [key, vb] : (*b)["metrics"].items()) {
        if (!vb.is_number() || !o["metrics"].contains(key) || !o["metrics"][key].is_number()) continue;
        const double d = o["metrics"][key].get<double>() - vb.get<double>();
        Acc& a = acc[key];
        ++a.n;
        a.sum += d;
        if (d > 0) ++a.higher;
        else if (d < 0) ++a.lower;
        else ++a.equal;
      }
    }
    ojson p;
    p["baseline"] = configs[0]["set"];
    p["config"] = configs[k]["set"];
    p["seeds"] = n;
    p["success"] = {{"both", both},
                    {"neither", neither},
                    {"only_baseline", only_base},
                    {"only_config", only_other},
                    {"mean_diff", n > 0 ? ojson(static_cast<double>(only_other - only_base) / n) : ojson(nullptr)}};
    ojson m = ojson::object();
    for (const auto& [key, a] : acc) {
      m[key] = {{"n", a.n}, {"mean_diff", a.sum / a.n}, {"higher", a.higher}, {"lower", a.lower}, {"equal", a.equal}};
    }
    p["metrics"] = m;
    out.push_back(std::move(p));
  }
  return out;
}

namespace {

// campaign.md of a --compare campaign: the configurations side by side, the failure reasons per configuration,
// the paired comparison with the baseline, the trials.
std::string compareMarkdown(const ojson& c) {
  std::ostringstream md;
  auto num = [](const ojson& v) { return v.is_number() ? fmt("%.4g", v.get<double>()) : std::string("-"); };
  auto signedNum = [](const ojson& v) { return v.is_number() ? fmt("%+.4g", v.get<double>()) : std::string("-"); };
  const auto& cmp = c["compare"];
  const auto& configs = c["configurations"];
  const size_t nc = configs.size();
  md << "# Campaign: " << c.value("scenario", std::string("?")) << ", " << c.value("n_trials", 0) << " trials x "
     << nc << " configurations of `" << cmp["key"].get<std::string>() << "`\n\n";
  md << "`" << c.value("command_line", std::string()) << "`\n\n";
  md << "campaign id `" << c.value("campaign_id", std::string()) << "`, ";
  size_t shard_trials = 0;
  for (const auto& b : configs) shard_trials = std::max(shard_trials, b["trials"].size());
  if (c["shard"].is_object()) {
    md << "shard " << c["shard"]["index"].get<int>() << "/" << c["shard"]["count"].get<int>() << " ("
       << shard_trials << " of the " << c.value("n_trials", 0) << " trials, in every configuration)";
  } else {
    md << "merged from " << c["merged_from"].size() << " shards";
  }
  md << ", seeds " << c.value("seed", 0LL) << " + trial index, the same seeds and draws in every configuration; "
     << "baseline `" << configs[0]["set"].get<std::string>() << "`\n\n";
  if (!c["randomize"].empty()) {
    md << "Randomised (uniform):";
    for (const auto& r : c["randomize"]) md << " `" << r["arg"].get<std::string>() << "`";
    md << "\n\n";
  }
  // Side by side.
  md << "| |";
  for (const auto& b : configs) md << " `" << b["set"].get<std::string>() << "` |";
  md << "\n| --- |";
  for (size_t k = 0; k < nc; ++k) md << " --- |";
  md << "\n| trials |";
  for (const auto& b : configs) md << " " << b["completed_trials"] << " |";
  md << "\n| success rate (95% Wilson interval) |";
  for (const auto& b : configs) {
    const auto& ci = b["success_rate_ci95"];
    md << " " << (b["success_rate"].is_number() ? fmt("%.1f%%", 100 * b["success_rate"].get<double>()) : "-") << " ("
       << fmt("%.1f", 100 * ci[0].get<double>()) << " - " << fmt("%.1f%%", 100 * ci[1].get<double>()) << ") |";
  }
  md << "\n";
  std::set<std::string> metric_names;
  for (const auto& b : configs) {
    for (const auto& [k, v] : b["metrics"].items()) metric_names.insert(k);
  }
  for (const auto& name : metric_names) {
    for (const char* stat : {"mean", "p50", "p95"}) {
      md << "| `" << name << "` " << stat << " |";
      for (const auto& b : configs) {
        const auto& m = b["metrics"];
        md << " " << (m.contains(name) ? num(m[name][stat]) : std::string("-")) << " |";
      }
      md << "\n";
    }
  }
  md << "\n";
  std::set<std::string> reasons;
  for (const auto& b : configs) {
    for (const auto& [k, v] : b["failure_reasons"].items()) reasons.insert(k);
  }
  if (!reasons.empty()) {
    md << "| failure reason |";
    for (const auto& b : configs) md << " `" << b["set"].get<std::string>() << "` |";
    md << "\n| --- |";
    for (size_t k = 0; k < nc; ++k) md << " --- |";
    md << "\n";
    for (const auto& r : reasons) {
      md << "| " << r << " |";
      for (const auto& b : configs) {
        md << " " << (b["failure_reasons"].contains(r) ? b["failure_reasons"][r].get<int>() : 0) << " |";
      }
      md << "\n";
    }
    md << "\n";
  }
  // Paired, seed by seed.
  for (const auto& p : c["paired"]) {
    md << "Paired by seed: `" << p["config"].get<std::string>() << "` vs the baseline `"
       << p["baseline"].get<std::string>() << "` (d = configuration - baseline on the same seed)\n\n";
    md << "| | seeds | mean d | d > 0 | d < 0 | d = 0 |\n| --- | --- | --- | --- | --- | --- |\n";
    const auto& s = p["success"];
    md << "| success (1/0; d > 0: only this one succeeded) | " << p["seeds"] << " | "
       << (s["mean_diff"].is_number() ? fmt("%+.1f pts", 100 * s["mean_diff"].get<double>()) : "-") << " | "
       << s["only_config"] << " | " << s["only_baseline"] << " | "
       << s["both"].get<int>() + s["neither"].get<int>() << " |\n";
    int same = 0;
    for (const auto& [k, v] : p["metrics"].items()) {
      if (v["equal"] == v["n"]) {
        ++same;
        continue;
      }
      md << "| `" << k << "` | " << v["n"] << " | " << signedNum(v["mean_diff"]) << " | " << v["higher"] << " | "
         << v["lower"] << " | " << v["equal"] << " |\n";
    }
    md << "\n";
    if (same > 0) md << same << " metric(s) equal on every seed, not listed.\n\n";
  }
  if (!c["paired"].empty()) {
    md << "Whether higher is better depends on the metric (an error, a time: lower is better).\n\n";
  }
  // The trials, one row per seed.
  md << "| trial | seed |";
  for (const auto& r : c["randomize"]) md << " `" << r["name"].get<std::string>() << "` |";
  for (const auto& b : configs) md << " `" << b["set"].get<std::string>() << "` |";
  md << "\n| --- | --- |";
  for (size_t i = 0; i < c["randomize"].size() + nc; ++i) md << " --- |";
  md << "\n";
  std::map<int, std::vector<const ojson*>> rows;
  for (size_t k = 0; k < nc; ++k) {
    for (const auto& t : configs[k]["trials"]) {
      auto& row = rows[t["index"].get<int>()];
      row.resize(nc, nullptr);
      row[k] = &t;
    }
  }
  for (const auto& [i, row] : rows) {
    const ojson* any = nullptr;
    for (const auto* t : row) any = any ? any : t;
    char name[32];
    std::snprintf(name, sizeof name, "trial-%04d", i);
    md << "| " << name << " | " << (*any)["seed"] << " |";
    for (const auto& r : c["randomize"]) {
      const auto& v = (*any)["values"];
      const std::string rn = r["name"].get<std::string>();
      md << " " << (v.contains(rn) ? fmt("%.6g", v[rn].get<double>()) : std::string("-")) << " |";
    }
    for (const auto* t : row) {
      if (!t) md << " - |";
      else if ((*t)["success"].get<bool>()) md << " yes |";
      else md << " no: " << t->value("failure", std::string()) << " |";
    }
    md << "\n";
  }
  md << "\nTrial folders: `" << configs[0]["dir"].get<std::string>() << "/trial-XXXX/`";
  for (size_t k = 1; k < nc; ++k) md << ", `" << configs[k]["dir"].get<std::string>() << "/trial-XXXX/`";
  md << ".\n";
  md << "\nWall time " << num(c["total_wall_time_s"]) << " s; the trials' wall times add up to "
     << num(c["trial_wall_time_sum_s"]) << " s on " << c["jobs"] << " jobs: parallel efficiency "
     << num(c["parallel_efficiency"]) << ".\n";
  md << "\nRerun a trial exactly: its `rerun` command in campaign.json (it carries the configuration's --set).\n";
  return md.str();
}

// campaign.md of a campaign without --compare.
std::string singleMarkdown(const ojson& c) {
  std::ostringstream md;
  auto num = [](const ojson& v) { return v.is_number() ? fmt("%.4g", v.get<double>()) : std::string("-"); };
  const auto& trials = c["trials"];
  md << "# Campaign: " << c.value("scenario", std::string("?")) << ", " << c.value("n_trials", 0) << " trials\n\n";
  md << "`" << c.value("command_line", std::string()) << "`\n\n";
  md << "campaign id `" << c.value("campaign_id", std::string()) << "`, ";
  if (c["shard"].is_object()) {
    md << "shard " << c["shard"]["index"].get<int>() << "/" << c["shard"]["count"].get<int>() << " ("
       << trials.size() << " of the trials)";
  } else {
    md << "merged from " << c["merged_from"].size() << " shards";
  }
  md << ", seeds " << c.value("seed", 0LL) << " + trial index\n\n";
  if (!c["randomize"].empty()) {
    md << "Randomised (uniform):";
    for (const auto& r : c["randomize"]) md << " `" << r["arg"].get<std::string>() << "`";
    md << "\n\n";
  }
  md << "| trials | successes | success rate | 95% Wilson interval |\n| --- | --- | --- | --- |\n";
  const auto& ci = c["success_rate_ci95"];
  md << "| " << c["completed_trials"] << " | " << c["successes"] << " | "
     << (c["success_rate"].is_number() ? fmt("%.1f%%", 100 * c["success_rate"].get<double>()) : "-") << " | "
     << fmt("%.1f%%", 100 * ci[0].get<double>()) << " - " << fmt("%.1f%%", 100 * ci[1].get<double>()) << " |\n\n";
  if (!c["metrics"].empty()) {
    md << "| metric | n | mean | p50 | p95 |\n| --- | --- | --- | --- | --- |\n";
    for (const auto& [k, v] : c["metrics"].items()) {
      md << "| `" << k << "` | " << v["n"] << " | " << num(v["mean"]) << " | " << num(v["p50"]) << " | "
         << num(v["p95"]) << " |\n";
    }
    md << "\n";
  }
  if (!c["failure_reasons"].empty()) {
    md << "| failure reason | trials |\n| --- | --- |\n";
    for (const auto& [k, v] : c["failure_reasons"].items()) md << "| " << k << " | " << v << " |\n";
    md << "\n";
  }
  md << "| trial | seed |";
  for (const auto& r : c["randomize"]) md << " `" << r["name"].get<std::string>() << "` |";
  md << " exit | success | wall [s] | failure |\n| --- | --- |";
  for (size_t i = 0; i < c["randomize"].size(); ++i) md << " --- |";
  md << " --- | --- | --- | --- |\n";
  for (const auto& t : trials) {
    md << "| " << t["dir"].get<std::string>() << " | " << t["seed"] << " |";
    for (const auto& r : c["randomize"]) {
      const auto& v = t["values"];
      const std::string name = r["name"].get<std::string>();
      md << " " << (v.contains(name) ? fmt("%.6g", v[name].get<double>()) : std::string("-")) << " |";
    }
    md << " " << (t["exit_code"].is_number() ? t["exit_code"].dump() : std::string("-")) << " | "
       << (t["success"].get<bool>() ? "yes" : "no") << " | " << num(t["wall_time_s"]) << " | "
       << t.value("failure", std::string()) << " |\n";
  }
  md << "\nWall time " << num(c["total_wall_time_s"]) << " s; the trials' wall times add up to "
     << num(c["trial_wall_time_sum_s"]) << " s on " << c["jobs"] << " jobs: parallel efficiency "
     << num(c["parallel_efficiency"]) << ".\n";
  md << "\nRerun a trial exactly: its `rerun` command in campaign.json.\n";
  return md.str();
}

}  // namespace

std::string campaignMarkdown(const ojson& c) {
  std::string md = c.contains("compare") ? compareMarkdown(c) : singleMarkdown(c);
  if (c.contains("interrupted")) {  // after the title and the command line
    const ojson& in = c["interrupted"];
    std::string stopped;
    for (const auto& t : in["stopped_trials"]) stopped += (stopped.empty() ? "" : ", ") + t["dir"].get<std::string>();
    const std::string note = "**Interrupted by " + in["signal"].get<std::string>() + "**: " +
                             std::to_string(in["finished_trials"].get<int>()) + " trial(s) finished (the tables), " +
                             std::to_string(in["stopped_trials"].size()) + " stopped" +
                             (stopped.empty() ? "" : " (" + stopped + ")") + ", " +
                             std::to_string(in["not_started_trials"].get<int>()) + " not started.\n\n";
    const auto at = md.find("\n\n", md.find("`"));
    md.insert(at == std::string::npos ? md.size() : at + 2, note);
  }
  return md;
}

ojson runCampaign(const CampaignOptions& o) {
  const CampaignPlan plan = planCampaign(o);
  const int cores = std::max(1u, std::thread::hardware_concurrency());
  const int jobs = o.jobs > 0 ? o.jobs : cores;
  std::vector<const TrialPlan*> mine;
  for (const auto& t : plan.all) {
    if (t.index % plan.shard.count == plan.shard.index) mine.push_back(&t);
  }
  const fs::path out(o.out_dir);
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec) throw InputError("--out " + o.out_dir + ": cannot create the folder: " + ec.message());
  const std::string sag = selfExe();
  const char* env_exe = std::getenv("SAG_CAMPAIGN_EXE");
  const std::string exe = env_exe && *env_exe ? env_exe : sag;
  const std::string exe_id = fileFingerprint(exe);  // trial.json: a trial kept by --resume ran this executable

  using Clock = std::chrono::steady_clock;
  struct Running {
    size_t slot;
    Clock::time_point start;
  };
  std::map<pid_t, Running> running;
  std::vector<ojson> records(mine.size());
  const auto t0 = Clock::now();
  size_t next = 0, done = 0, resumed = 0;
  double resumed_wall = 0;
  int ok = 0;
  // --compare: done and ok per configuration, and the trials per configuration in this shard.
  const size_t n_configs = std::max<size_t>(1, plan.configs.size());
  std::vector<int> c_done(n_configs, 0), c_ok(n_configs, 0);
  const size_t c_total = mine.size() / n_configs;
  // On a terminal, one line redrawn at each trial; otherwise (a log file) a line a minute at most.
  const bool tty = isatty(STDERR_FILENO);
  const bool progress = o.progress;
  double last_line = 0;
  auto report = [&] {
    if (!progress) return;
    const double el = std::chrono::duration<double>(Clock::now() - t0).count();
    if (!tty && (done == 0 || el - last_line < o.log_every_s)) return;
    last_line = el;
    const size_t ran = done - resumed;  // the ETA from the trials run now
    const std::string eta = ran > 0 ? ", eta " + etaText(el / ran * (mine.size() - done)) : "";
    const std::string kept_text = resumed > 0 ? ", " + std::to_string(resumed) + " resumed" : "";
    std::string per;  // e.g. " (impedance 3/10 2 ok, velocity 4/10 4 ok)"
    for (size_t k = 0; k < plan.configs.size(); ++k) {
      per += (k ? ", " : " (") + plan.configs[k].value + " " + std::to_string(c_done[k]) + "/" +
             std::to_string(c_total) + " " + std::to_string(c_ok[k]) + " ok";
    }
    if (!per.empty()) per += ")";
    std::fprintf(stderr, tty ? "\r[campaign] %zu/%zu done, %d ok%s%s%s   " : "[campaign] %zu/%zu done, %d ok%s%s%s\n",
                 done, mine.size(), ok, per.c_str(), kept_text.c_str(), eta.c_str());
    std::fflush(stderr);
  };
  auto count = [&](size_t slot) {
    const TrialPlan& t = *mine[slot];
    ++done;
    const bool success = records[slot]["success"].get<bool>();
    if (success) ++ok;
    if (t.config >= 0) {
      ++c_done[t.config];
      if (success) ++c_ok[t.config];
    }
    report();
  };
  auto finish = [&](size_t slot, int status, bool spawned, const std::string& err, double wall) {
    const TrialPlan& t = *mine[slot];
    records[slot] = trialRecord(t, plan.randomize, t.config >= 0 ? plan.configs[t.config].set : std::string(),
                                rerunCommand(sag, plan.scenario, t), out / t.dir, status, spawned, err, wall);
    if (spawned) {
      const ojson keep = {{"campaign_id", plan.id}, {"executable", exe}, {"executable_fnv1a", exe_id},
                          {"record", records[slot]}};
      // Written aside and renamed: a campaign killed meanwhile leaves no torn record.
      const fs::path tmp = out / t.dir / "trial.json.tmp";
      std::ofstream(tmp) << keep.dump(2) << "\n";
      std::error_code rename_ec;
      fs::rename(tmp, out / t.dir / "trial.json", rename_ec);
    }
    count(slot);
  };
  // --resume: the record of a finished trial of this very campaign, trial and executable, or null.
  auto kept = [&](const TrialPlan& t) -> ojson {
    std::ifstream in(out / t.dir / "trial.json");
    if (!in || exe_id.empty()) return nullptr;
    ojson j;
    try {
      in >> j;
    } catch (const nlohmann::json::exception&) {
      return nullptr;  // not a record (e.g. edited by hand): run the trial again
    }
    if (!j.is_object() || j.value("campaign_id", "") != plan.id || j.value("executable_fnv1a", "") != exe_id ||
        !j.contains("record") || !j["record"].is_object()) {
      return nullptr;
    }
    const ojson& r = j["record"];
    if (r.value("index", -1) != t.index || r.value("dir", "") != t.dir ||
        r.value("rerun", "") != rerunCommand(sag, plan.scenario, t) || r.value("interrupted", false) ||
        !fs::exists(out / t.dir / "summary.json")) {
      return nullptr;
    }
    return r;
  };
  report();
  // SIGINT/SIGTERM (main's StopSignals): forwarded to the running trials, which stop at the end of a tick and write
  // their folders; no new trial starts; campaign.json holds the finished trials and marks the stopped ones.
  int stop = 0;
  std::vector<size_t> stopped;  // the slots running when the signal came
  while (done < mine.size()) {
    if (!stop && (stop = stopSignal()) != 0) {
      for (const auto& [pid, r] : running) {
        kill(pid, stop);
        stopped.push_back(r.slot);
      }
    }
    if (stop && running.empty()) break;
    while (!stop && next < mine.size() && static_cast<int>(running.size()) < jobs) {
      const size_t slot = next++;
      const TrialPlan& t = *mine[slot];
      const fs::path dir = out / t.dir;
      if (o.resume) {
        ojson r = kept(t);
        if (!r.is_null()) {
          if (r.contains("wall_time_s") && r["wall_time_s"].is_number()) resumed_wall += r["wall_time_s"].get<double>();
          records[slot] = std::move(r);
          ++resumed;
          count(slot);
          continue;
        }
      }
      fs::remove_all(dir, ec);  // a trial folder of an earlier campaign in the same place
      fs::create_directories(dir, ec);
      std::vector<std::string> args{exe, "run", plan.scenario, "--out", dir.string(),
                                    "--seed", std::to_string(t.seed), "--no-video", "--no-plots"};
      for (const auto& s : t.sets) {
        args.push_back("--set");
        args.push_back(s);
      }
      std::vector<char*> argv;
      for (auto& a : args) argv.push_back(a.data());
      argv.push_back(nullptr);
      posix_spawn_file_actions_t fa;
      posix_spawn_file_actions_init(&fa);
      const std::string log = (dir / "run.log").string();
      posix_spawn_file_actions_addopen(&fa, STDOUT_FILENO, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      posix_spawn_file_actions_adddup2(&fa, STDOUT_FILENO, STDERR_FILENO);
      posix_spawn_file_actions_addclose(&fa, STDIN_FILENO);
      pid_t pid = 0;
      const auto start = Clock::now();
      const int rc = posix_spawn(&pid, exe.c_str(), &fa, nullptr, argv.data(), environ);
      posix_spawn_file_actions_destroy(&fa);
      if (rc != 0) {
        finish(slot, 0, false, exe + ": " + std::strerror(rc), 0.0);
        continue;
      }
      running[pid] = {slot, start};
    }
    if (running.empty()) continue;
    int status = 0;
    const pid_t pid = waitpid(-1, &status, WNOHANG);  // polled, so that a signal is seen within 50 ms
    if (pid < 0) {
      if (errno == EINTR) continue;
      throw std::runtime_error(std::string("sag campaign: waitpid: ") + std::strerror(errno));
    }
    if (pid == 0) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      continue;
    }
    const auto it = running.find(pid);
    if (it == running.end()) continue;
    const double wall = std::chrono::duration<double>(Clock::now() - it->second.start).count();
    const size_t slot = it->second.slot;
    running.erase(it);
    finish(slot, status, true, "", wall);
  }
  if (progress && tty) std::fprintf(stderr, "\n");
  const double total = std::chrono::duration<double>(Clock::now() - t0).count();

  ojson c;
  c["campaign_id"] = plan.id;
  c["command_line"] = o.command_line;
  c["scenario"] = plan.scenario;
  c["scenario_file"] = resolveScenario(plan.scenario);
  c["n_trials"] = plan.trials;
  c["seed"] = plan.seed;
  ojson seeds = ojson::array();
  for (const auto* t : mine) {
    if (t->config <= 0) seeds.push_back(t->seed);  // with --compare, once per trial index
  }
  c["seeds"] = seeds;
  c["shard"] = {{"index", plan.shard.index}, {"count", plan.shard.count}};
  ojson rnd = ojson::array();
  for (const auto& s : plan.randomize) {
    rnd.push_back({{"arg", s.text}, {"name", s.name()}, {"key", s.key}, {"index", s.index >= 0 ? ojson(s.index) : ojson(nullptr)},
                   {"lo", s.lo}, {"hi", s.hi}, {"integer", s.integer}});
  }
  c["randomize"] = rnd;
  c["sets"] = plan.sets;
  if (!plan.configs.empty()) c["compare"] = compareJson(plan);
  c["sag"] = sag;
  c["jobs"] = jobs;
  if (o.resume) c["resumed_trials"] = resumed;  // kept from an earlier run (trial.json), not run again
  // Stopped by a signal: the statistics are those of the trials that finished; the stopped ones (their folders
  // hold what they reached) and the number never started are listed apart.
  std::vector<ojson> finished;
  ojson stopped_records = ojson::array();
  for (size_t slot = 0; slot < next; ++slot) {
    const bool was_stopped = std::find(stopped.begin(), stopped.end(), slot) != stopped.end();
    if (was_stopped && records[slot].value("interrupted", false)) stopped_records.push_back(std::move(records[slot]));
    else finished.push_back(std::move(records[slot]));
  }
  if (stop) {
    c["interrupted"] = {{"signal", signalName(stop)}, {"finished_trials", finished.size()},
                        {"stopped_trials", stopped_records}, {"not_started_trials", mine.size() - next}};
  }
  // Efficiency over the job slots that could be busy (a shard of 3 trials on 8 cores keeps at most 3).
  const int slots = std::max<int>(1, std::min<int>(jobs, static_cast<int>(mine.size())));
  addResults(c, std::move(finished), total, slots * total, resumed_wall);
  writeOutputs(out, c);
  return c;
}

ojson mergeCampaigns(const std::vector<std::string>& dirs, const std::string& out_dir, const std::string& cmd) {
  if (dirs.empty()) throw InputError("sag campaign-merge: expected the folders of a campaign's shards");
  if (out_dir.empty()) throw InputError("--out: expected the merged campaign's folder");
  std::vector<ojson> parts;
  std::map<int, std::string> seen;  // shard index -> folder
  int count = -1;
  std::string id, first;
  for (const auto& d : dirs) {
    ojson j = loadCampaignJson(d);
    if (!j["shard"].is_object()) {
      throw InputError(d + ": a merged campaign, not a shard (merge the shards' own folders)");
    }
    if (j.contains("interrupted")) {
      throw InputError(d + ": a shard stopped by " + j["interrupted"].value("signal", std::string("a signal")) +
                       " (" + std::to_string(j["interrupted"].value("finished_trials", 0)) +
                       " trials finished): run it again before merging");
    }
    const int idx = j["shard"]["index"].get<int>(), k = j["shard"]["count"].get<int>();
    const std::string jid = j["campaign_id"].get<std::string>();
    auto describe = [](const ojson& x) {
      std::string cmp;
      if (x.contains("compare") && x["compare"].is_object()) {
        cmp = ", --compare " + x["compare"].value("key", std::string("?")) + "=";
        for (size_t v = 0; v < x["compare"]["values"].size(); ++v) {
          cmp += (v ? "," : "") + x["compare"]["values"][v].get<std::string>();
        }
      }
      return x["campaign_id"].get<std::string>() + " (" + x.value("scenario", std::string("?")) + ", " +
             std::to_string(x.value("n_trials", 0)) + " trials, seed " + std::to_string(x.value("seed", 0LL)) + cmp +
             ")";
    };
    if (parts.empty()) {
      id = jid;
      count = k;
      first = d;
    } else if (jid != id) {
      throw InputError(d + ": a shard of another campaign: id " + describe(j) + ", but " + first + " is " +
                       describe(parts.front()));
    } else if (k != count) {
      throw InputError(d + ": shard " + std::to_string(idx) + "/" + std::to_string(k) + ", but " + first +
                       " is one of " + std::to_string(count) + " shards (the shards of one campaign share K)");
    }
    if (seen.count(idx)) {
      throw InputError(d + ": shard " + std::to_string(idx) + "/" + std::to_string(k) + " given twice (also " +
                       seen[idx] + ")");
    }
    seen[idx] = d;
    parts.push_back(std::move(j));
  }
  std::string missing;
  for (int i = 0; i < count; ++i) {
    if (!seen.count(i)) missing += (missing.empty() ? "" : ", ") + std::to_string(i) + "/" + std::to_string(count);
  }
  if (!missing.empty()) {
    throw InputError("sag campaign-merge: campaign " + id + " has " + std::to_string(count) +
                     " shards; missing: shard " + missing);
  }
  const fs::path out(out_dir);
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec) throw InputError("--out " + out_dir + ": cannot create the folder: " + ec.message());
  std::vector<ojson> trials;
  ojson from = ojson::array();
  double total_max = 0, slot_time = 0;
  for (size_t p = 0; p < parts.size(); ++p) {
    const auto& j = parts[p];
    const std::string& d = dirs[p];
    // With --compare the trials are in the configurations' blocks.
    ojson shard_trials = ojson::array();
    if (j.contains("configurations")) {
      for (const auto& b : j["configurations"]) {
        for (const auto& t : b["trials"]) shard_trials.push_back(t);
      }
    } else {
      shard_trials = j["trials"];
    }
    const int n = static_cast<int>(shard_trials.size());
    const double total = j.value("total_wall_time_s", 0.0);
    const int jobs = j.value("jobs", 1);
    total_max = std::max(total_max, total);
    slot_time += std::max(1, std::min(jobs, n)) * total;
    from.push_back({{"dir", d}, {"shard", std::to_string(j["shard"]["index"].get<int>()) + "/" + std::to_string(count)},
                    {"trials", n}, {"jobs", jobs}, {"total_wall_time_s", total}});
    for (auto t : shard_trials) {
      const fs::path rel = (fs::absolute(d) / t["dir"].get<std::string>()).lexically_normal().lexically_relative(
          fs::absolute(out).lexically_normal());
      t["dir"] = rel.string();
      trials.push_back(std::move(t));
    }
  }
  // Index order; with --compare index, then configuration (the order of a single run).
  auto config_of = [](const ojson& t) { return t.value("config_index", 0); };
  std::sort(trials.begin(), trials.end(), [&](const ojson& a, const ojson& b) {
    const int ia = a["index"].get<int>(), ib = b["index"].get<int>();
    return ia != ib ? ia < ib : config_of(a) < config_of(b);
  });
  const ojson& h = parts.front();
  const int n_all = h.value("n_trials", 0);
  const bool compare = h.contains("compare");
  const int n_configs = compare ? static_cast<int>(h["compare"]["values"].size()) : 1;
  if (static_cast<int>(trials.size()) != n_all * n_configs) {
    throw InputError("sag campaign-merge: the shards hold " + std::to_string(trials.size()) + " trials, campaign " +
                     id + " has " + std::to_string(n_all * n_configs) +
                     (compare ? " (" + std::to_string(n_all) + " x " + std::to_string(n_configs) + " configurations)"
                              : std::string()));
  }
  for (int i = 0; i < n_all * n_configs; ++i) {
    const ojson& t = trials[i];
    if (t["index"].get<int>() != i / n_configs || config_of(t) != i % n_configs) {
      throw InputError("sag campaign-merge: trial " + std::to_string(i / n_configs) +
                       (compare ? " of configuration " + h["compare"]["sets"][i % n_configs].get<std::string>()
                                : std::string()) +
                       " of campaign " + id + " is missing");
    }
  }
  ojson c;
  c["campaign_id"] = id;
  c["command_line"] = cmd;
  for (const char* k : {"scenario", "scenario_file", "n_trials", "seed"}) c[k] = h[k];
  ojson seeds = ojson::array();
  for (const auto& t : trials) {
    if (config_of(t) == 0) seeds.push_back(t["seed"]);  // with --compare, once per trial index
  }
  c["seeds"] = seeds;
  c["shard"] = nullptr;
  c["merged_from"] = from;
  for (const char* k : {"randomize", "sets"}) c[k] = h[k];
  if (compare) c["compare"] = h["compare"];
  c["sag"] = h["sag"];
  int jobs_sum = 0;
  for (const auto& f : from) jobs_sum += f["jobs"].get<int>();
  c["jobs"] = jobs_sum;
  // The shards may have run one after another or side by side: the longest one, and the efficiency over every
  // shard's job slots.
  addResults(c, std::move(trials), total_max, slot_time);
  writeOutputs(out, c);
  return c;
}

}  // namespace sag::app
