// The benchmark's report: benchmark.json, benchmark.md and failures.png over the categories' campaigns
// (app/benchmark.h).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "app/benchmark.h"
#include "app/campaign.h"
#include "common/config.h"

namespace sag::app {

namespace fs = std::filesystem;
using ojson = nlohmann::ordered_json;

std::string failureClass(const std::string& reason) {
  static const std::regex number(R"([-+]?\d+(\.\d+)?)");
  return std::regex_replace(reason, number, "N");
}

namespace {

// One block of the report: the statistics of these trials, and their failures by class.
ojson block(const std::vector<const ojson*>& trials) {
  ojson list = ojson::array();
  for (const ojson* t : trials) list.push_back(*t);
  const ojson stats = campaignStatistics(list);
  ojson b;
  b["scenes"] = stats["completed_trials"];
  b["grasped"] = stats["successes"];
  b["success_rate"] = stats["success_rate"];
  b["success_rate_ci95"] = stats["success_rate_ci95"];
  const ojson& m = stats["metrics"];
  b["time_to_grasp_s"] = m.contains("time_to_grasp_s") ? m["time_to_grasp_s"] : ojson(nullptr);
  int collided = 0;
  std::map<std::string, int> classes;
  for (const ojson* t : trials) {
    const ojson& tm = t->contains("metrics") ? (*t)["metrics"] : ojson::object();
    if (tm.contains("robot_obstacle_contacts") && tm["robot_obstacle_contacts"].is_number() &&
        tm["robot_obstacle_contacts"].get<double>() > 0) {
      ++collided;
    }
    if (!t->value("success", false)) classes[failureClass(t->value("failure", std::string("unknown")))]++;
  }
  b["scenes_with_collision"] = collided;
  std::vector<std::pair<std::string, int>> cs(classes.begin(), classes.end());
  std::stable_sort(cs.begin(), cs.end(), [](const auto& a, const auto& b) { return a.second > b.second; });
  ojson fc = ojson::object();
  for (const auto& [k, n] : cs) fc[k] = n;
  b["failure_classes"] = fc;
  return b;
}

std::string percent(const ojson& v) {
  if (!v.is_number()) return "-";
  char s[16];
  std::snprintf(s, sizeof(s), "%.1f%%", 100 * v.get<double>());
  return s;
}

std::string timeText(const ojson& t) {
  if (!t.is_object()) return "-";
  char s[48];
  std::snprintf(s, sizeof(s), "%.0f s (%.0f s)", t["p50"].get<double>(), t["mean"].get<double>());
  return s;
}

std::string markdown(const ojson& j) {
  std::ostringstream md;
  md << "# Benchmark " << j["benchmark"].get<std::string>() << "\n\n" << j["description"].get<std::string>()
     << "\n\n`" << j["command_line"].get<std::string>() << "`\n\n";
  md << "| category | scenes | grasped | rate | 95% CI (Wilson) | time to grasp, p50 (mean) | scenes with a collision |"
        " most frequent failure |\n| --- | --- | --- | --- | --- | --- | --- | --- |\n";
  auto row = [&](const std::string& name, const ojson& b) {
    const ojson& ci = b["success_rate_ci95"];
    const ojson& fc = b["failure_classes"];
    md << "| " << name << " | " << b["scenes"] << " | " << b["grasped"] << " | " << percent(b["success_rate"]) << " | "
       << percent(ci[0]) << " - " << percent(ci[1]) << " | " << timeText(b["time_to_grasp_s"]) << " | "
       << b["scenes_with_collision"] << " | " << (fc.empty() ? std::string("-") : fc.begin().key() + " (" +
                                                                   std::to_string(fc.begin().value().get<int>()) + ")")
       << " |\n";
  };
  for (const auto& [name, b] : j["categories"].items()) row(name, b);
  row("**all**", j["overall"]);
  const ojson& g = j["goal"];
  md << "\nGoal: " << percent(g["overall"]) << " overall (" << (g["overall_met"].get<bool>() ? "met" : "not met")
     << "), " << percent(g["per_category"]) << " in every category ("
     << (g["per_category_met"].get<bool>() ? "met" : "not met") << ").";
  if (!j["anchor"].get<std::string>().empty()) md << " Anchor: " << j["anchor"].get<std::string>() << ".";
  md << "\n\n## Failures by class\n\n| failure | scenes |\n| --- | --- |\n";
  for (const auto& [k, n] : j["overall"]["failure_classes"].items()) md << "| " << k << " | " << n << " |\n";
  md << "\n## Failed scenes\n\n";
  if (j["failed"].empty()) md << "None.\n";
  for (const auto& f : j["failed"]) {
    md << "- `" << f["dir"].get<std::string>() << "` (seed " << f["seed"] << "): " << f["failure"].get<std::string>()
       << "; `" << f["rerun"].get<std::string>() << "`\n";
  }
  if (j.contains("failures_sheet")) md << "\n![the failed scenes](" << j["failures_sheet"].get<std::string>() << ")\n";
  return md.str();
}

// failures.png: each failed scene's failure_frame.png, 4 a row, labelled with its folder.
bool writeFailureSheet(const std::string& dir, const ojson& failed, const std::string& out) {
  constexpr int kCols = 4, kW = 320, kH = 180, kMax = 48;
  std::vector<std::pair<cv::Mat, std::string>> tiles;
  for (const auto& f : failed) {
    if (static_cast<int>(tiles.size()) >= kMax) break;
    const cv::Mat img = cv::imread((fs::path(dir) / f["dir"].get<std::string>() / "failure_frame.png").string());
    if (img.empty()) continue;
    cv::Mat small;
    cv::resize(img, small, cv::Size(kW, kH), 0, 0, cv::INTER_AREA);
    tiles.emplace_back(small, f["dir"].get<std::string>());
  }
  if (tiles.empty()) return false;
  const int rows = (static_cast<int>(tiles.size()) + kCols - 1) / kCols;
  cv::Mat sheet(rows * (kH + 20), kCols * kW, CV_8UC3, cv::Scalar(255, 255, 255));
  for (size_t i = 0; i < tiles.size(); ++i) {
    const int r = static_cast<int>(i) / kCols, c = static_cast<int>(i) % kCols;
    tiles[i].first.copyTo(sheet(cv::Rect(c * kW, r * (kH + 20) + 20, kW, kH)));
    cv::putText(sheet, tiles[i].second, cv::Point(c * kW + 4, r * (kH + 20) + 15), cv::FONT_HERSHEY_SIMPLEX, 0.45,
                cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  }
  return cv::imwrite(out, sheet);
}

}  // namespace

ojson reportBenchmark(const BenchmarkSpec& spec, const std::string& dir, const std::string& command_line) {
  ojson j;
  j["benchmark"] = spec.name;
  j["file"] = spec.file;
  j["description"] = spec.description;
  j["scenario"] = spec.scenario;
  j["command_line"] = command_line;
  std::vector<ojson> campaigns;  // kept alive: the blocks point into them
  campaigns.reserve(spec.categories.size());
  std::vector<const ojson*> all;
  ojson cats = ojson::object(), failed = ojson::array();
  bool every_category = true;
  for (const auto& c : spec.categories) {
    const fs::path file = fs::path(dir) / c.name / "campaign.json";
    std::ifstream in(file);
    if (!in) throw InputError(file.string() + ": missing (run the benchmark, or this shard's categories, first)");
    campaigns.push_back(ojson::parse(in));
    std::vector<const ojson*> trials;
    for (const auto& t : campaigns.back()["trials"]) {
      trials.push_back(&t);
      all.push_back(&t);
      if (t.value("success", false)) continue;
      failed.push_back({{"dir", c.name + "/" + t.value("dir", std::string())},
                        {"seed", t["seed"]},
                        {"failure", t.value("failure", std::string("unknown"))},
                        {"rerun", t.value("rerun", std::string())}});
    }
    cats[c.name] = block(trials);
    const ojson& rate = cats[c.name]["success_rate"];
    every_category = every_category && rate.is_number() && rate.get<double>() >= spec.goal_per_category;
  }
  j["categories"] = cats;
  j["overall"] = block(all);
  const ojson& rate = j["overall"]["success_rate"];
  j["goal"] = {{"overall", spec.goal_overall},
               {"per_category", spec.goal_per_category},
               {"overall_met", rate.is_number() && rate.get<double>() >= spec.goal_overall},
               {"per_category_met", every_category}};
  j["anchor"] = spec.anchor;
  j["failed"] = failed;
  if (writeFailureSheet(dir, failed, (fs::path(dir) / "failures.png").string())) j["failures_sheet"] = "failures.png";
  std::ofstream(fs::path(dir) / "benchmark.json") << j.dump(2) << "\n";
  std::ofstream(fs::path(dir) / "benchmark.md") << markdown(j);
  return j;
}

}  // namespace sag::app
