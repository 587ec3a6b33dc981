// The benchmark (app/benchmark.h): its spec and the errors of a bad one (the file and the key named), the failure
// classes, and the report over the categories' campaigns (per category and overall, the Wilson interval, the
// collisions, the failures counted by class, the failed scenes' sheet) on campaign.json files written here.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include <opencv2/imgcodecs.hpp>

#include "app/benchmark.h"
#include "app/campaign.h"
#include "common/config.h"

namespace fs = std::filesystem;
using namespace sag::app;
using ojson = nlohmann::ordered_json;

namespace {

fs::path tempDir(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / "sag_test_benchmark" / name;
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

std::string errorOf(const std::string& file) {
  try {
    loadBenchmark(file);
  } catch (const sag::InputError& e) {
    return e.what();
  }
  return "";
}

fs::path writeSpec(const fs::path& dir, const std::string& body) {
  const fs::path f = dir / "spec.yaml";
  std::ofstream(f) << body;
  return f;
}

ojson trial(const std::string& dir, int seed, bool ok, const std::string& failure = "", int contacts = 0) {
  ojson t = {{"index", seed % 1000}, {"seed", seed}, {"dir", dir}, {"success", ok}, {"rerun", "sag run ..."}};
  t["metrics"] = {{"robot_obstacle_contacts", contacts}};
  if (ok) t["metrics"]["time_to_grasp_s"] = 40.0 + seed % 10;
  if (!ok) t["failure"] = failure;
  return t;
}

}  // namespace

// sag-rooms: six categories, 200 scenes, each category its own seeds.
TEST(Benchmark, TheShippedSpecHasSixCategoriesOf200Scenes) {
  const BenchmarkSpec b = loadBenchmark("sag-rooms");
  EXPECT_EQ(b.scenario, "sag-room");
  ASSERT_EQ(b.categories.size(), 6u);
  int scenes = 0;
  for (size_t i = 0; i < b.categories.size(); ++i) {
    scenes += b.categories[i].scenes;
    for (size_t k = 0; k < i; ++k) {  // seed ranges do not overlap
      const auto& a = b.categories[k];
      EXPECT_GE(b.categories[i].first_seed, a.first_seed + a.scenes) << b.categories[i].name;
    }
  }
  EXPECT_EQ(scenes, 200);
  EXPECT_DOUBLE_EQ(b.goal_overall, 0.90);
  EXPECT_DOUBLE_EQ(b.goal_per_category, 0.80);
}

TEST(Benchmark, ABadSpecNamesTheFileAndTheKey) {
  const fs::path d = tempDir("bad");
  const std::string head = "benchmark:\n  scenario: sag-room\n  categories:\n";
  std::string e = errorOf(writeSpec(d, head + "    open: {scenes: 0, first_seed: 1}\n").string());
  EXPECT_NE(e.find("spec.yaml: key 'benchmark.categories.open.scenes'"), std::string::npos) << e;
  e = errorOf(writeSpec(d, head + "    open: {first_seed: 1}\n").string());
  EXPECT_NE(e.find("'benchmark.categories.open.scenes': missing"), std::string::npos) << e;
  e = errorOf(writeSpec(d, head + "    attic: {scenes: 3, first_seed: 1}\n").string());
  EXPECT_NE(e.find("'benchmark.categories.attic'"), std::string::npos) << e;
  EXPECT_NE(e.find("scene.category"), std::string::npos) << e;
  e = errorOf(writeSpec(d, "benchmark:\n  categories:\n    open: {scenes: 3, first_seed: 1}\n").string());
  EXPECT_NE(e.find("'benchmark.scenario': missing"), std::string::npos) << e;
  e = errorOf(writeSpec(d, "benchmark:\n  scenario: nosuch\n  categories:\n    open: {scenes: 3, first_seed: 1}\n").string());
  EXPECT_NE(e.find("unknown scenario 'nosuch'"), std::string::npos) << e;
  e = errorOf("no-such-benchmark");
  EXPECT_NE(e.find("unknown benchmark 'no-such-benchmark'"), std::string::npos) << e;
}

TEST(Benchmark, AlikeFailuresShareAClass) {
  EXPECT_EQ(failureClass("the object lies on its side at (1.20, -0.35, 0.52) m"),
            "the object lies on its side at (N, N, N) m");
  EXPECT_EQ(failureClass("Approach: not done within 60 s"), "Approach: not done within N s");
}

// Two categories' campaigns: open 3 of 4 (one failure with a collision), lying 0 of 2 (the same failure at two
// places). Per category and overall: the counts, the Wilson interval, the time to grasp of the grasped scenes,
// the collisions, the failures by class, the goal; the failed scene with a frame is on the sheet.
TEST(Benchmark, TheReportCountsPerCategoryAndOverall) {
  const fs::path d = tempDir("report");
  const fs::path spec = writeSpec(d, "benchmark:\n  scenario: sag-room\n  description: test\n  categories:\n"
                                     "    open: {scenes: 4, first_seed: 1000}\n"
                                     "    lying: {scenes: 2, first_seed: 4000}\n"
                                     "  goal: {overall: 0.9, per_category: 0.8}\n");
  const BenchmarkSpec b = loadBenchmark(spec.string());
  ojson open = {{"trials", {trial("trial-0000", 1000, true), trial("trial-0001", 1001, true),
                            trial("trial-0002", 1002, true),
                            trial("trial-0003", 1003, false, "check no_collision failed", 2)}}};
  ojson lying = {{"trials", {trial("trial-0000", 4000, false, "the object lies on its side at (1.2, 0.3, 0.5) m"),
                             trial("trial-0001", 4001, false, "the object lies on its side at (2.0, -1.1, 0.6) m")}}};
  fs::create_directories(d / "open" / "trial-0003");
  fs::create_directories(d / "lying");
  std::ofstream(d / "open" / "campaign.json") << open.dump();
  std::ofstream(d / "lying" / "campaign.json") << lying.dump();
  cv::imwrite((d / "open" / "trial-0003" / "failure_frame.png").string(), cv::Mat(360, 640, CV_8UC3, cv::Scalar(0, 0, 255)));
  const ojson j = reportBenchmark(b, d.string(), "sag benchmark test");
  EXPECT_EQ(j["categories"]["open"]["scenes"], 4);
  EXPECT_EQ(j["categories"]["open"]["grasped"], 3);
  EXPECT_EQ(j["categories"]["open"]["scenes_with_collision"], 1);
  EXPECT_DOUBLE_EQ(j["categories"]["open"]["time_to_grasp_s"]["mean"].get<double>(), 41.0);  // 40, 41, 42
  EXPECT_EQ(j["categories"]["lying"]["grasped"], 0);
  EXPECT_EQ(j["categories"]["lying"]["failure_classes"]["the object lies on its side at (N, N, N) m"], 2);
  EXPECT_EQ(j["overall"]["scenes"], 6);
  EXPECT_EQ(j["overall"]["grasped"], 3);
  const Interval ci = wilsonInterval(3, 6);
  EXPECT_NEAR(j["overall"]["success_rate_ci95"][0].get<double>(), ci.lo, 1e-12);
  EXPECT_NEAR(j["overall"]["success_rate_ci95"][1].get<double>(), ci.hi, 1e-12);
  EXPECT_FALSE(j["goal"]["overall_met"].get<bool>());
  EXPECT_FALSE(j["goal"]["per_category_met"].get<bool>());
  EXPECT_EQ(j["failed"].size(), 3u);
  EXPECT_EQ(j["failures_sheet"], "failures.png");
  const cv::Mat sheet = cv::imread((d / "failures.png").string());
  EXPECT_EQ(sheet.cols, 4 * 320);  // one row of four places, one frame in it
  EXPECT_EQ(sheet.rows, 200);
  std::ifstream md(d / "benchmark.md");
  const std::string text((std::istreambuf_iterator<char>(md)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("| open | 4 | 3 | 75.0% |"), std::string::npos) << text;
  EXPECT_NE(text.find("| **all** | 6 | 3 | 50.0% |"), std::string::npos) << text;
  EXPECT_NE(text.find("not met"), std::string::npos);
}
