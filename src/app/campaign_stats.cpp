// The campaign's statistics: success rate with its Wilson interval, metrics' percentiles, the paired comparison.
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


}  // namespace sag::app
