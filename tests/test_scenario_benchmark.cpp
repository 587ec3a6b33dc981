// CI's short version of the sag-rooms benchmark (issue 27): one scene of each category through `sag benchmark`
// for real (one campaign per category, `sag run` children on two jobs): benchmark.json has every category, each
// failed scene its failure_frame.png and a place on failures.png, and benchmark.md its table. The full benchmark
// (200 scenes) runs from scripts/benchmark-rooms.sh; its table is docs/results/sag-rooms.md.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "support/test_robot.h"

namespace fs = std::filesystem;

TEST(BenchmarkCli, OneSceneOfEachCategory) {
  const fs::path dir = fs::temp_directory_path() / ("sag_test_benchmark_cli" + sag::test::testRobot());
  fs::remove_all(dir);
  // --keep-mcap none: the 6 scenes record no run.mcap (test_scenario_mcap tests it).
  const std::string robot = sag::test::testRobot().empty() ? "" : " --robot " + sag::test::testRobot();
  const std::string cmd = std::string(SAG_BINARY) + " benchmark sag-rooms --scenes 1 --jobs 2 --keep-mcap none" +
                          robot + " --out " + dir.string() + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  std::string out;
  std::array<char, 4096> buf{};
  while (fgets(buf.data(), buf.size(), p)) out += buf.data();
  const int status = pclose(p);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << out;
  std::ifstream in(dir / "benchmark.json");
  ASSERT_TRUE(in.good()) << out;
  const nlohmann::json j = nlohmann::json::parse(in);
  ASSERT_EQ(j["categories"].size(), 6u);
  for (const auto& [name, b] : j["categories"].items()) EXPECT_EQ(b["scenes"], 1) << name;
  EXPECT_EQ(j["overall"]["scenes"], 6);
  const int failed = 6 - j["overall"]["grasped"].get<int>();
  EXPECT_EQ(j["failed"].size(), static_cast<size_t>(failed));
  for (const auto& f : j["failed"]) {
    EXPECT_TRUE(fs::exists(dir / f["dir"].get<std::string>() / "failure_frame.png")) << f.dump();
  }
  EXPECT_EQ(fs::exists(dir / "failures.png"), failed > 0);
  EXPECT_TRUE(fs::exists(dir / "benchmark.md"));
  EXPECT_NE(out.find("scenes grasped"), std::string::npos) << out;
}
