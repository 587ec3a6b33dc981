// Scenario tests of the locomotion issue: the real pipeline (MuJoCo world, RobotModel, trunk controller with
// the QP, leg controller, trot) end to end. Camera rendering is off: it plays no part in these outcomes.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>

#include "common/math.h"
#include "support/pipeline.h"

using namespace sag;

namespace {

// A sideways push on the base: `paper_n` on the paper's 140 kg robot, scaled to the test robot's mass (the same
// velocity change).
std::string sidePush(double paper_n, double start_s, double duration_s) {
  char text[160];
  std::snprintf(text, sizeof(text), "pushes=[{body: %s, force: [0, %.1f, 0], start_s: %g, duration_s: %g}]",
                test::baseBody().c_str(), paper_n * test::massRatio(), start_s, duration_s);
  return text;
}

// Every monitor silent on the shipped scenarios. On another robot the arm may hold for a moment (arm_following,
// whose 5 deg bound is Kinova's, for the Gen3): on the Z1 the trotting push drives z1_joint5 12 mrad past it for
// 0.16 s (docs/robots.md); at most two holds' length (supervisor.arm_following.min_hold_s 0.2 s).
std::string unexpectedMonitors(const nlohmann::json& j) {
  if (test::testRobot().empty()) return test::monitorViolations(j);
  nlohmann::json others = j;
  const auto& arm = j["supervisor"]["monitors"]["arm_following"];
  if (arm["ticks"].get<long>() <= 400) others["supervisor"]["monitors"].erase("arm_following");
  return test::monitorViolations(others);
}

nlohmann::json run(const std::string& name, std::vector<std::string> sets = {}) {
  sets.push_back("camera.enabled=false");
  bool success = false;
  const auto j = test::runSummary(name, sets, &success);
  EXPECT_TRUE(j["completed"].get<bool>()) << j.dump(2);
  EXPECT_FALSE(j["fell"].get<bool>());
  EXPECT_EQ(j["mujoco_warnings"].get<int>(), 0);
  EXPECT_EQ(j["metrics"]["supervisor"].get<std::string>(), "none");
  EXPECT_EQ(unexpectedMonitors(j), "") << name;
  EXPECT_TRUE(success) << j.dump(2);
  return j;
}

}  // namespace

TEST(ScenarioLocomotion, TrunkControllerStands10sWithin1cmAnd1deg) {
  const auto j = run("stand", {"scenario.duration_s=10"});
  EXPECT_LT(j["metrics"]["base_height_max_error_m"].get<double>(), 0.01);
  EXPECT_LT(j["metrics"]["max_tilt_deg"].get<double>(), 1.0);
}

TEST(ScenarioLocomotion, TrotsInPlace30sWithTheArmOnBoard) {
  const auto j = run("trot-in-place");
  EXPECT_NEAR(j["sim_time_s"].get<double>(), 30.0, 1e-6);
  EXPECT_LT(j["metrics"]["drift_m"].get<double>(), 0.3);
  EXPECT_LT(j["metrics"]["max_tilt_deg"].get<double>(), 5.0);
}

TEST(ScenarioLocomotion, WalksAt0p3mpsWithin15Percent) {
  const auto j = run("walk");
  EXPECT_NEAR(j["metrics"]["mean_forward_speed"].get<double>(), 0.3, 0.15 * 0.3);
}

TEST(ScenarioLocomotion, TurnsInPlace180degWithin15deg) {
  const auto j = run("turn");
  EXPECT_NEAR(j["metrics"]["heading_change_deg"].get<double>(), 180.0, 15.0);
}

TEST(ScenarioLocomotion, RecoversFromA200NSidePushWhileTrotting) {
  const auto j = run("push");
  EXPECT_TRUE(j["metrics"]["recovered"].get<bool>());
}

// "Recovered" is back to the commanded motion: walking at 0.3 m/s, the base velocity is compared with the command
// (against zero, the walk itself would be 0.3 m/s of "error", at the 0.3 m/s bound).
// (`walk`: 6 m of free floor ahead; `push` walking would meet the stool.)
TEST(ScenarioLocomotion, RecoversFromA200NSidePushWhileWalking) {
  const auto j = run("walk", {"scenario.duration_s=10", "success.checks=[recovered, tilt]",
                              sidePush(200.0, 4.0, 0.2)});
  EXPECT_TRUE(j["metrics"]["recovered"].get<bool>());
  EXPECT_LT(j["metrics"]["speed_error_after_push_mps"].get<double>(), 0.3);
  EXPECT_GT(j["metrics"]["drift_m"].get<double>(), 0.3 * 6.0);  // it did walk: 0.3 m/s from 1.5 s, after the ramp
}

TEST(ScenarioLocomotion, StartAndStopTransitionsHaveNoTorqueJump) {
  // Stand -> trot -> walk -> trot -> stand. The largest tick-to-tick leg torque change within 0.3 s of the
  // gait starting and stopping must not exceed the largest one of the steady gait in between (touchdown
  // load ramps set that scale).
  test::Pipeline p("trot-start-stop", {"camera.enabled=false"});
  const app::Scenario& s = p.s;
  ActuatorVector prev = ActuatorVector::Zero();
  double t_stop = -1, step_transition = 0, step_steady = 0;
  bool was_trotting = false;
  std::vector<std::pair<double, double>> steps;  // (t, step)
  for (int k = 0; k < static_cast<int>(s.sim.duration_s / p.world.timestep()); ++k) {
    const double t = p.world.time();
    const ActuatorVector& applied = p.tick();
    if (k > 0) steps.emplace_back(t, (applied - prev).head<kNumLegJoints>().cwiseAbs().maxCoeff());
    prev = applied;
    const bool trotting = p.out().trotting;
    if (was_trotting && !trotting) t_stop = t;
    was_trotting = trotting;
  }
  ASSERT_GT(t_stop, s.robot.behaviour.script.gait_stop_s);  // the gait did stop, at a four-feet window after the request
  for (const auto& [t, step] : steps) {
    const bool near = std::fabs(t - s.robot.behaviour.script.gait_start_s) < 0.3 || std::fabs(t - t_stop) < 0.3;
    (near ? step_transition : step_steady) = std::max(near ? step_transition : step_steady, step);
  }
  EXPECT_LE(step_transition, step_steady);
  // And that scale is a ramp, not a jump: under 20% of the smallest leg torque limit per ms (measured:
  // 26.2 N m on the EKF, 25.7 on the base's reference, at a touchdown's load ramp).
  double limit = INFINITY;  // the smallest leg torque limit (the paper's robot: 173 N m)
  for (int a = 0; a < kNumLegJoints; ++a) {
    limit = std::min(limit, p.world.model()->actuator_ctrlrange[2 * p.world.robotIds().actuator[a] + 1]);
  }
  EXPECT_LT(step_steady, 0.20 * limit);
  EXPECT_EQ(p.world.warnings().total, 0);
}

TEST(ScenarioLocomotion, AnImpossibleCommandIsClampedAndRecorded) {
  // 5 m/s forward is beyond max_vx (0.6 m/s): the planner clamps it, the run records it, the robot walks.
  const auto j = test::runSummary("walk", {"camera.enabled=false", "scenario.duration_s=6", "command.vx=5.0",
                                           "success.checks=[tilt]"});
  EXPECT_GT(j["metrics"]["command_clamped_ticks"].get<int>(), 1000);
  EXPECT_NEAR(j["metrics"]["mean_forward_speed"].get<double>(), 0.6, 0.15 * 0.6);
  EXPECT_FALSE(j["fell"].get<bool>());
}

TEST(ScenarioLocomotion, AFallTripsTheSupervisorIntoDampingAndIsRecorded) {
  // 3000 N for 0.3 s (900 N s, 6.4 m/s on 140 kg; scaled to the robot's mass) knocks the robot over.
  bool success = true;
  const auto j = test::runSummary("trot-in-place",
                                  {"camera.enabled=false", "scenario.duration_s=6",
                                   sidePush(3000.0, 2.0, 0.3)},
                                  &success);
  EXPECT_FALSE(success);
  EXPECT_TRUE(j["fell"].get<bool>());
  EXPECT_EQ(j["metrics"]["supervisor"].get<std::string>(), "trunk roll/pitch beyond the fall bound");
  EXPECT_EQ(j["mujoco_warnings"].get<int>(), 0);
}

TEST(ScenarioLocomotion, BaseHeightAndPitchCommandsAreTracked) {
  // The Grasp phase leans the trunk: theta_b^d = atan(z_so / x_so). Command 8 deg nose down and 0.45 m.
  test::Pipeline p("stand", {"camera.enabled=false", "command.pitch_deg=8", "command.height_m=0.45"});
  p.run(4.0);
  const RobotState st = p.world.measure().state;
  // Rate limits: 0.1 m/s and 0.3 rad/s, so both are reached within 1 s; the PD settles in the rest.
  EXPECT_NEAR(pitchOf(st.base_quat.toRotationMatrix()) * 180.0 / M_PI, 8.0, 1.0);
  EXPECT_NEAR(st.base_pos.z(), 0.45, 0.01);
  EXPECT_FALSE(p.robot.wbc().supervisor().tripped());
}

TEST(ScenarioLocomotion, ANaNInTheStateEstimateDegradesToDampingWithFiniteTorques) {
  test::Pipeline p("arm-track", {"camera.enabled=false"});
  p.run(1.0);  // trotting, arm in impedance mode
  RobotSensors bad = p.readSensors();
  bad.qd[kArmJoint + 2] = std::nan("");
  const ActuatorVector tau = p.control(bad);
  EXPECT_TRUE(tau.allFinite());
  EXPECT_TRUE(p.robot.wbc().supervisor().tripped());
  EXPECT_EQ(p.robot.wbc().supervisor().reason(), control::SafetyReason::NonFiniteState);
  // Damping mode from then on: every command finite and opposing the joint velocities.
  for (int k = 0; k < 200; ++k) EXPECT_TRUE(p.tick().allFinite());
  EXPECT_EQ(p.world.warnings().total, 0);
}
