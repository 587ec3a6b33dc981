// Scenario test: the real pipeline (sim, RobotModel, stand controller, camera at 30 Hz) end to end.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>

#include "app/run_log.h"
#include "app/run_summary.h"
#include "app/runner.h"
#include "app/scenario.h"
#include "support/pipeline.h"

using namespace sag;

TEST(ScenarioStand, TrunkControllerHoldsTheBaseWithin2cmFor5sWithoutWarnings) {
  const auto s = test::loadTestScenario("stand", {});
  ASSERT_DOUBLE_EQ(s.sim.duration_s, 5.0);
  app::RunOptions o;
  o.out_dir = (std::filesystem::temp_directory_path() / ("sag_scenario_stand" + test::testRobot())).string();
  o.video = false;
  o.progress = false;
  const auto r = app::runScenario(s, o);
  const auto& m = r.summary["metrics"];
  EXPECT_TRUE(r.summary["completed"].get<bool>());
  EXPECT_FALSE(r.summary["fell"].get<bool>());
  EXPECT_EQ(r.summary["mujoco_warnings"].get<int>(), 0);
  EXPECT_LT(m["base_height_max_error_m"].get<double>(), 0.02);
  // The nominal stance height, command.height_m (the paper's robot: 0.460 m of HFE over the foot + 0.032 m of foot
  // radius = 0.492 m; `sag info` checks that the home posture's soles reach the floor there within 1 cm).
  EXPECT_NEAR(m["final_base_height_m"].get<double>(), s.robot.behaviour.script.command.height, 0.02);
  EXPECT_LT(m["max_tilt_deg"].get<double>(), 1.0);
  EXPECT_TRUE(r.success);
  // The camera rendered at 30 Hz for 5 s.
  EXPECT_NEAR(r.summary["timing"]["camera_render_ms"]["samples"].get<int>(), 150, 1);
  // summary.json reads back as a RunSummary (app/run_summary.h, as `sag campaign` reads it) and writes the same.
  std::ifstream in(o.out_dir + "/summary.json");
  const nlohmann::json file = nlohmann::json::parse(in);
  const app::RunSummary back = file.get<app::RunSummary>();
  EXPECT_TRUE(back.success);
  EXPECT_EQ(back.supervisor.monitors.size(), 7u);
  EXPECT_EQ(nlohmann::json(back), file);
  // log.csv is written from one column table (app/run_log.h): its header, and every row as wide.
  std::ifstream log(o.out_dir + "/log.csv");
  std::string line;
  ASSERT_TRUE(std::getline(log, line));
  std::string header;
  for (const auto& c : app::logColumns(s.robot.robot)) header += (header.empty() ? "" : ",") + c.header;
  EXPECT_EQ(line, header);
  int rows = 0;
  while (std::getline(log, line)) {
    ++rows;
    const long columns = static_cast<long>(app::logColumns(s.robot.robot).size());
    EXPECT_EQ(std::count(line.begin(), line.end(), ','), columns - 1) << rows;
  }
  EXPECT_NEAR(rows, 500, 2);  // 5 s at log.rate_hz 100
}

TEST(ScenarioStand, SidePushOf100NIsAbsorbed) {
  auto s = test::loadTestScenario("stand-push", {});
  app::RunOptions o;
  o.out_dir = (std::filesystem::temp_directory_path() / "sag_scenario_stand_push").string();
  o.video = false;
  o.progress = false;
  s.sim.camera_enabled = false;
  const auto r = app::runScenario(s, o);
  EXPECT_FALSE(r.summary["fell"].get<bool>());
  EXPECT_EQ(r.summary["mujoco_warnings"].get<int>(), 0);
  EXPECT_TRUE(r.success) << r.summary.dump(2);
}

TEST(ScenarioStand, FoundationPostureControllerHoldsTheBaseWithin2cm) {
  auto s = test::loadTestScenario("stand-posture", {"camera.enabled=false"});
  app::RunOptions o;
  o.out_dir = (std::filesystem::temp_directory_path() / "sag_scenario_stand_posture").string();
  o.video = false;
  o.progress = false;
  const auto r = app::runScenario(s, o);
  EXPECT_EQ(r.summary["mujoco_warnings"].get<int>(), 0);
  EXPECT_LT(r.summary["metrics"]["base_height_max_error_m"].get<double>(), 0.02);
  EXPECT_TRUE(r.success) << r.summary.dump(2);
}

TEST(ScenarioStand, ARunWhereMuJoCoResetTheStateIsAFailedRun) {
  // 1e12 N on the bottle for 10 ms: NaN/huge accelerations, MuJoCo resets the state and warns.
  auto s = test::loadTestScenario("stand", {"camera.enabled=false", "scenario.duration_s=2",
                                       "pushes=[{body: bottle, force: [1e12, 0, 0], start_s: 0.5, duration_s: 0.01}]"});
  app::RunOptions o;
  o.out_dir = (std::filesystem::temp_directory_path() / "sag_scenario_mujoco_reset").string();
  o.video = false;
  o.progress = false;
  const auto r = app::runScenario(s, o);
  EXPECT_FALSE(r.success);
  EXPECT_FALSE(r.summary["completed"].get<bool>());
  EXPECT_GE(r.summary["mujoco_warnings"].get<int>(), 1);
  EXPECT_NE(r.summary["fall_reason"].get<std::string>().find("MuJoCo reset the state"), std::string::npos);
  EXPECT_NEAR(r.summary["sim_time_s"].get<double>(), 0.5, 0.01);  // stopped at the reset, not run on
}

// The one fall rule of `sag run` and `sag view` (SimSetup::fallReason): a non-finite state is called so, not a
// tilt (issue 24, found while reading it: NaN failed every comparison and fell through to "tilt"), and a NaN tilt
// with a finite position is a fall too.
TEST(ScenarioStand, TheFallRuleNamesEachReason) {
  sag::app::SimSetup s;  // fall below 0.25 m or beyond 60 deg
  const Eigen::Vector3d up(0, 0, 0.5), low(0, 0, 0.2), nan(0, 0, std::nan(""));
  EXPECT_EQ(s.fallReason(up, 10.0), nullptr);
  EXPECT_STREQ(s.fallReason(low, 10.0), "trunk below fall.min_base_height_m");
  EXPECT_STREQ(s.fallReason(up, 70.0), "trunk tilt beyond fall.max_tilt_deg");
  EXPECT_STREQ(s.fallReason(nan, 10.0), "trunk state not finite");
  EXPECT_STREQ(s.fallReason(up, std::nan("")), "trunk state not finite");
}
