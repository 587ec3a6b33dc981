#include "app/campaign.h"

#include <fcntl.h>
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

#include "app/scenario.h"

extern char** environ;

namespace sag::app {
namespace fs = std::filesystem;
using ojson = nlohmann::ordered_json;

namespace {

// Shortest text that reads back as the same double (std::to_chars), so a value passed as --set is exactly
// the value recorded.
std::string numberText(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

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
ojson trialRecord(const TrialPlan& t, const std::vector<RandomizeSpec>& specs, const std::string& rerun,
                  const fs::path& dir, int status, bool spawned, const std::string& spawn_error, double wall) {
  ojson r;
  r["index"] = t.index;
  r["seed"] = t.seed;
  r["dir"] = t.dir;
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
  } else if (WIFEXITED(status)) {
    exited = true;
    code = WEXITSTATUS(status);
    r["exit_code"] = code;
  } else {
    failure = "crashed: unknown wait status " + std::to_string(status);
  }
  nlohmann::json summary;
  bool have_summary = false;
  if (exited) {
    std::ifstream in(dir / "summary.json");
    if (in) {
      try {
        in >> summary;
        have_summary = summary.is_object();
      } catch (const nlohmann::json::exception&) {
        failure = "unreadable summary.json (exit " + std::to_string(code) + ")";
      }
    } else {
      failure = "no summary.json (exit " + std::to_string(code) + ")";
    }
  }
  bool success = false;
  ojson metrics = ojson::object();
  if (have_summary) {
    success = code == 0 && summary.value("success", false);
    if (summary.contains("sim_time_s")) r["sim_time_s"] = summary["sim_time_s"];
    if (summary.contains("metrics")) flattenMetrics(summary["metrics"], "", metrics);
    if (!success) {
      const std::string fall = summary.value("fall_reason", "");
      std::string behaviour;
      if (summary.contains("behaviour") && summary["behaviour"].is_object()) {
        behaviour = summary["behaviour"].value("failure", "");
      }
      std::string failed_checks;
      if (summary.contains("checks") && summary["checks"].is_object()) {
        for (const auto& [k, v] : summary["checks"].items()) {
          if (v.is_boolean() && !v.get<bool>()) failed_checks += (failed_checks.empty() ? "" : ", ") + k;
        }
      }
      if (!fall.empty()) failure = fall;
      else if (!behaviour.empty()) failure = behaviour;
      else if (!failed_checks.empty()) failure = "checks failed: " + failed_checks;
      else if (summary.value("mujoco_warnings", 0) > 0) failure = "MuJoCo warnings";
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
    if (!j.is_object() || !j.contains("campaign_id") || !j.contains("trials") || !j.contains("shard")) {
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
                       const std::vector<std::string>& randomize, const std::vector<std::string>& sets) {
  std::string text = "scenario=" + scenario + "\ntrials=" + std::to_string(trials) + "\nseed=" + std::to_string(seed);
  for (const auto& r : randomize) text += "\nrandomize=" + r;
  for (const auto& s : sets) text += "\nset=" + s;
  std::uint64_t h = 1469598103934665603ull;  // FNV-1a 64
  for (unsigned char ch : text) {
    h ^= ch;
    h *= 1099511628211ull;
  }
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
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
  // Each range's ends must be values the scenario accepts (e.g. a probability in [0, 1]).
  for (const auto& s : plan.randomize) {
    for (double end : {s.integer ? std::ceil(s.lo) : s.lo, s.integer ? std::floor(s.hi) : s.hi}) {
      // The other specs keep the scenario's value: set only this one.
      std::vector<RandomizeSpec> one{s};
      auto sets = o.sets;
      for (const auto& a : randomSets(one, {end}, base.config)) sets.push_back(a);
      try {
        (void)loadScenario(o.scenario, sets);
      } catch (const InputError& e) {
        throw InputError("--randomize " + s.text + ": the scenario rejects " + s.name() + " = " + numberText(end) +
                         ": " + e.what());
      }
    }
  }
  plan.id = campaignId(o.scenario, o.trials, plan.seed, o.randomize, o.sets);
  for (int i = 0; i < o.trials; ++i) {
    TrialPlan t;
    t.index = i;
    t.seed = plan.seed + i;
    t.values = drawTrial(plan.randomize, plan.seed, i);
    t.sets = o.sets;
    for (const auto& a : randomSets(plan.randomize, t.values, base.config)) t.sets.push_back(a);
    t.dir = trialDir(i);
    plan.all.push_back(t);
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

std::string campaignMarkdown(const ojson& c) {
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

  using Clock = std::chrono::steady_clock;
  struct Running {
    size_t slot;
    Clock::time_point start;
  };
  std::map<pid_t, Running> running;
  std::vector<ojson> records(mine.size());
  const auto t0 = Clock::now();
  size_t next = 0, done = 0;
  int ok = 0;
  const bool progress = o.progress && isatty(STDERR_FILENO);
  auto report = [&] {
    if (!progress) return;
    const double el = std::chrono::duration<double>(Clock::now() - t0).count();
    const std::string eta = done > 0 ? ", eta " + etaText(el / done * (mine.size() - done)) : "";
    std::fprintf(stderr, "\r[campaign] %zu/%zu done, %d ok%s   ", done, mine.size(), ok, eta.c_str());
    std::fflush(stderr);
  };
  auto finish = [&](size_t slot, int status, bool spawned, const std::string& err, double wall) {
    const TrialPlan& t = *mine[slot];
    records[slot] = trialRecord(t, plan.randomize, rerunCommand(sag, plan.scenario, t), out / t.dir, status, spawned,
                                err, wall);
    ++done;
    if (records[slot]["success"].get<bool>()) ++ok;
    report();
  };
  report();
  while (done < mine.size()) {
    while (next < mine.size() && static_cast<int>(running.size()) < jobs) {
      const size_t slot = next++;
      const TrialPlan& t = *mine[slot];
      const fs::path dir = out / t.dir;
      fs::remove_all(dir, ec);  // a trial folder of an earlier campaign in the same place
      fs::create_directories(dir, ec);
      std::vector<std::string> args{exe, "run", plan.scenario, "--out", dir.string(),
                                    "--seed", std::to_string(t.seed), "--no-video"};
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
    const pid_t pid = waitpid(-1, &status, 0);
    if (pid < 0) {
      if (errno == EINTR) continue;
      throw std::runtime_error(std::string("sag campaign: waitpid: ") + std::strerror(errno));
    }
    const auto it = running.find(pid);
    if (it == running.end()) continue;
    const double wall = std::chrono::duration<double>(Clock::now() - it->second.start).count();
    const size_t slot = it->second.slot;
    running.erase(it);
    finish(slot, status, true, "", wall);
  }
  if (progress) std::fprintf(stderr, "\n");
  const double total = std::chrono::duration<double>(Clock::now() - t0).count();

  ojson c;
  c["campaign_id"] = plan.id;
  c["command_line"] = o.command_line;
  c["scenario"] = plan.scenario;
  c["scenario_file"] = resolveScenario(plan.scenario);
  c["n_trials"] = plan.trials;
  c["seed"] = plan.seed;
  ojson seeds = ojson::array();
  for (const auto* t : mine) seeds.push_back(t->seed);
  c["seeds"] = seeds;
  c["shard"] = {{"index", plan.shard.index}, {"count", plan.shard.count}};
  ojson rnd = ojson::array();
  for (const auto& s : plan.randomize) {
    rnd.push_back({{"arg", s.text}, {"name", s.name()}, {"key", s.key}, {"index", s.index >= 0 ? ojson(s.index) : ojson(nullptr)},
                   {"lo", s.lo}, {"hi", s.hi}, {"integer", s.integer}});
  }
  c["randomize"] = rnd;
  c["sets"] = plan.sets;
  c["sag"] = sag;
  c["jobs"] = jobs;
  ojson trials = ojson::array();
  for (auto& r : records) trials.push_back(std::move(r));
  const ojson stats = campaignStatistics(trials);
  for (const auto& [k, v] : stats.items()) c[k] = v;
  c["total_wall_time_s"] = total;
  // Efficiency over the job slots that could be busy (a shard of 3 trials on 8 cores keeps at most 3).
  const int slots = std::max<int>(1, std::min<int>(jobs, static_cast<int>(mine.size())));
  c["parallel_efficiency"] = total > 0 ? c["trial_wall_time_sum_s"].get<double>() / (slots * total) : 0.0;
  c["trials"] = trials;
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
    const int idx = j["shard"]["index"].get<int>(), k = j["shard"]["count"].get<int>();
    const std::string jid = j["campaign_id"].get<std::string>();
    auto describe = [](const ojson& x) {
      return x["campaign_id"].get<std::string>() + " (" + x.value("scenario", std::string("?")) + ", " +
             std::to_string(x.value("n_trials", 0)) + " trials, seed " + std::to_string(x.value("seed", 0LL)) + ")";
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
    const int n = static_cast<int>(j["trials"].size());
    const double total = j.value("total_wall_time_s", 0.0);
    const int jobs = j.value("jobs", 1);
    total_max = std::max(total_max, total);
    slot_time += std::max(1, std::min(jobs, n)) * total;
    from.push_back({{"dir", d}, {"shard", std::to_string(j["shard"]["index"].get<int>()) + "/" + std::to_string(count)},
                    {"trials", n}, {"jobs", jobs}, {"total_wall_time_s", total}});
    for (auto t : j["trials"]) {
      const fs::path rel = (fs::absolute(d) / t["dir"].get<std::string>()).lexically_normal().lexically_relative(
          fs::absolute(out).lexically_normal());
      t["dir"] = rel.string();
      trials.push_back(std::move(t));
    }
  }
  std::sort(trials.begin(), trials.end(),
            [](const ojson& a, const ojson& b) { return a["index"].get<int>() < b["index"].get<int>(); });
  const ojson& h = parts.front();
  const int n_all = h.value("n_trials", 0);
  if (static_cast<int>(trials.size()) != n_all) {
    throw InputError("sag campaign-merge: the shards hold " + std::to_string(trials.size()) + " trials, campaign " +
                     id + " has " + std::to_string(n_all));
  }
  for (int i = 0; i < n_all; ++i) {
    if (trials[i]["index"].get<int>() != i) {
      throw InputError("sag campaign-merge: trial " + std::to_string(i) + " of campaign " + id + " is missing");
    }
  }
  ojson c;
  c["campaign_id"] = id;
  c["command_line"] = cmd;
  for (const char* k : {"scenario", "scenario_file", "n_trials", "seed"}) c[k] = h[k];
  ojson seeds = ojson::array();
  for (const auto& t : trials) seeds.push_back(t["seed"]);
  c["seeds"] = seeds;
  c["shard"] = nullptr;
  c["merged_from"] = from;
  for (const char* k : {"randomize", "sets", "sag"}) c[k] = h[k];
  int jobs_sum = 0;
  for (const auto& f : from) jobs_sum += f["jobs"].get<int>();
  c["jobs"] = jobs_sum;
  ojson tl = ojson::array();
  for (auto& t : trials) tl.push_back(std::move(t));
  const ojson stats = campaignStatistics(tl);
  for (const auto& [k, v] : stats.items()) c[k] = v;
  // The shards may have run one after another or side by side: the longest one, and the efficiency over every
  // shard's job slots.
  c["total_wall_time_s"] = total_max;
  c["parallel_efficiency"] = slot_time > 0 ? c["trial_wall_time_sum_s"].get<double>() / slot_time : 0.0;
  c["trials"] = tl;
  writeOutputs(out, c);
  return c;
}

}  // namespace sag::app
