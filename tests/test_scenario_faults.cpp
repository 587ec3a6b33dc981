// Scenario tests of the fault injection (sim/faults.h) in the real pipeline: the fault path with nothing to inject
// is the nominal run bit for bit, a NaN estimate puts the robot in damping within one tick, a velocity kick of the
// standing robot changes the trunk's velocity by about dv; visual-servo-trot and sag-bottle still succeed with the
// model mismatches, and sag-bottle with 20% of the frames dropped and 100 ms more latency.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "app/runner.h"
#include "app/scenario.h"
#include "sim/sensor_faults.h"
#include "support/pipeline.h"

using namespace sag;
namespace fs = std::filesystem;

namespace {
app::RunResult runInto(const std::string& scenario, const std::vector<std::string>& sets, const std::string& tag) {
  const auto s = test::loadTestScenario(scenario, sets);
  app::RunOptions o;
  o.out_dir = (fs::temp_directory_path() / ("sag_scenario_faults_" + test::testRobot() + tag)).string();
  o.video = false;
  o.progress = false;
  return app::runScenario(s, o);
}

// The test robot's joints the faults name: leg 0's knee (the paper's robot: LF_KFE), the arm's first joint from slot
// 4 on (J4; the Z1's joint 3) and its last (J7).
const RobotDescription& robotUnderTest() {
  static const RobotDescription robot = test::loadTestScenario("stand", {"camera.enabled=false"}).robot.robot;
  return robot;
}
std::string knee() { return robotUnderTest().jointName(2); }
std::string arm4() {
  int j = kArmJoint + 3;
  while (!robotUnderTest().hasJoint(j)) ++j;
  return robotUnderTest().jointName(j);
}
std::string armLast() { return robotUnderTest().jointName(kArmJoint + 6); }

std::string fileText(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}
}  // namespace

TEST(ScenarioFaults, TheFaultPathWithNothingToInjectIsTheNominalRunBitForBit) {
  // A stuck encoder and a limp joint that start after the end: the estimate, the truth model of the record and the
  // actuator stage all run, and change nothing.
  const std::vector<std::string> base = {"camera.enabled=false", "scenario.duration_s=1.5"};
  std::vector<std::string> idle = base;
  idle.insert(idle.end(), {"faults.state.stuck_channel=" + knee(), "faults.state.stuck_start_s=10",
                           "faults.state.stuck_ticks=5", "faults.actuator.limp_joint=" + armLast(),
                           "faults.actuator.limp_start_s=10", "faults.actuator.delay_ticks=0"});
  const auto a = runInto("trot-in-place", base, "nominal");
  const auto b = runInto("trot-in-place", idle, "idle");
  EXPECT_TRUE(a.summary["faults"].empty());
  EXPECT_EQ(b.summary["faults"]["state"]["stuck"]["channel"], knee());
  EXPECT_EQ(b.summary["faults"]["actuator"]["limp_joint"], armLast());
  const std::string la = fileText(a.out_dir + "/log.csv"), lb = fileText(b.out_dir + "/log.csv");
  ASSERT_GT(la.size(), 1000u);
  EXPECT_TRUE(la == lb) << "the logs differ";
  EXPECT_EQ(a.summary["metrics"].dump(), b.summary["metrics"].dump());
}

// An encoder's NaN (a leg joint, an arm joint, every sensor) reaches the state: the Supervisor damps within the
// tick. A lost IMU or torque reading does not: the EKF coasts and the contacts hold, the robot keeps standing.
TEST(ScenarioFaults, ANaNEncoderDampsWithinOneTickALostImuOrTorqueReadingIsRiddenThrough) {
  for (const std::string& channel : {knee(), arm4(), std::string("all"), std::string("imu"), std::string("torques")}) {
    const bool trips = channel != "imu" && channel != "torques";
    test::Pipeline p("stand", {"camera.enabled=false", "faults.state.dropout_channel=" + channel,
                               "faults.state.dropout_start_s=0.5", "faults.state.dropout_ticks=3"});
    sim::SensorFaults faults(p.s.sim.faults.state);
    const control::SupervisorParams& sp = p.s.robot.wbc.supervisor;
    bool checked = false;
    for (int k = 0; k < 600; ++k) {
      RobotSensors readings = p.readSensors();
      faults.apply(readings);
      const ActuatorVector tau = p.control(readings);
      ASSERT_TRUE(tau.allFinite()) << channel << " at " << readings.time_s;
      const control::Supervisor& sup = p.robot.wbc().supervisor();
      if (readings.time_s < 0.5 - 1e-9 || !trips) {
        ASSERT_FALSE(sup.tripped()) << channel << " at " << readings.time_s;
      } else if (!checked) {  // the first tick of the dropout
        checked = true;
        EXPECT_TRUE(sup.tripped()) << channel;
        EXPECT_EQ(sup.reason(), control::SafetyReason::NonFiniteState) << channel;
        EXPECT_NEAR(sup.tripTime(), readings.time_s, 1e-12) << channel;
        // Damping: -D qd of the readings, 0 where they are NaN.
        for (int j = 0; j < kNumLegJoints; ++j) {
          const double qd = readings.qd[j];
          EXPECT_EQ(tau[j], std::isfinite(qd) ? -sp.leg_damping * qd : 0.0) << channel << " " << j;
        }
      }
      p.world.setCommand(tau);
      p.world.step();
    }
    EXPECT_EQ(checked, trips) << channel;
    if (!trips) {
      EXPECT_GT(p.world.measure().state.base_pos.z(), 0.45) << channel;  // still standing
    }
  }
}

TEST(ScenarioFaults, TheSummarySaysTheRunWasDampedForANaNBurst) {
  const auto r = runInto("stand", {"camera.enabled=false", "scenario.duration_s=1.5", "faults.state.dropout_channel=all",
                                   "faults.state.dropout_start_s=1.0", "faults.state.dropout_ticks=5"},
                         "nan_burst");
  EXPECT_FALSE(r.success);
  EXPECT_EQ(r.summary["metrics"]["supervisor"], "non-finite state estimate");
  EXPECT_EQ(r.summary["faults"]["state"]["dropout"]["ticks"], 5);
  EXPECT_EQ(r.summary["faults"]["state"]["dropout"]["channel"], "all");
  EXPECT_EQ(r.summary["mujoco_warnings"].get<int>(), 0);
}

TEST(ScenarioFaults, AKickOfDvChangesTheStandingTrunksVelocityByAboutDv) {
  // dv = 0.5 m/s lateral over 50 ms: F = m dv / 0.05 s, about 1.4 kN on the trunk's COM. The stance legs push back
  // (the trunk controller's damping, kd_lin 700 N s/m, at most 350 N against 1.4 kN), so the trunk reaches
  // about dv at the end of the window, less by up to 15 %.
  const double dv = 0.5, start = 1.0, window = 0.05;
  test::Pipeline p("stand", {"camera.enabled=false", "faults.world.kicks=[{start_s: 1.0, delta_v_mps: [0, 0.5, 0]}]"});
  double v_before = NAN, v_after = NAN, v_max = 0;
  for (int k = 0; k < 1300; ++k) {
    const RobotState st = p.world.measure().state;
    if (std::fabs(st.time_s - start) < 5e-4) v_before = st.base_linvel_world.y();
    if (std::fabs(st.time_s - (start + window)) < 5e-4) v_after = st.base_linvel_world.y();
    v_max = std::max(v_max, st.base_linvel_world.y());
    p.tick();
  }
  ASSERT_TRUE(std::isfinite(v_before) && std::isfinite(v_after));
  EXPECT_NEAR(v_before, 0.0, 0.01);
  EXPECT_NEAR(v_after - v_before, dv, 0.15 * dv) << "max " << v_max;
  EXPECT_EQ(p.world.warnings().total, 0);
}

TEST(ScenarioFaults, ALimpKneeAppliesNoTorqueFromItsStartAndTheLogSaysSo) {
  const auto r = runInto("stand", {"camera.enabled=false", "scenario.duration_s=1.0", "faults.actuator.limp_joint=" + knee(),
                                   "faults.actuator.limp_start_s=0.5"},
                         "limp");
  EXPECT_EQ(r.summary["faults"]["actuator"]["limp_joint"], knee());
  std::ifstream log(r.out_dir + "/log.csv");
  std::string line;
  std::getline(log, line);
  int col = -1, i = 0;
  std::stringstream header(line);
  for (std::string name; std::getline(header, name, ','); ++i) {
    if (name == "tau_" + knee()) col = i;
  }
  ASSERT_GE(col, 0);
  int before = 0, after = 0;
  while (std::getline(log, line)) {
    std::stringstream row(line);
    std::string cell;
    double t = 0, tau = 0;
    for (int k = 0; std::getline(row, cell, ','); ++k) {
      if (k == 0) t = std::stod(cell);
      if (k == col) tau = std::stod(cell);
    }
    if (t < 0.5 - 1e-9) before += std::fabs(tau) > 1.0;  // the knee carries a quarter of 140 kg: tens of N m
    else after += tau != 0.0;
  }
  EXPECT_GT(before, 10);
  EXPECT_EQ(after, 0);
}

// A lateral kick for the test robot: the paper robot's dv scaled to the same capture-point shift relative to the
// stance's half-width (LIPM: the shift is dv / omega, omega = sqrt(g / h)): dv (w / w_paper) sqrt(h_paper / h),
// with w the feet's mean lateral distance from the trunk at the start and h the commanded height.
double lateralKick(double paper_dv) {
  auto stance = [](const app::Scenario& s, double& w, double& h) {
    const app::Simulation sim(s);
    const mjData* d = sim.world().data();
    const RobotIds& ids = sim.world().robotIds();
    w = 0;
    for (int l = 0; l < kNumLegs; ++l) w += std::fabs(d->site_xpos[3 * ids.foot_site[l] + 1] - d->xpos[3 * ids.base_body + 1]);
    w /= kNumLegs;
    h = s.robot.behaviour.script.command.height;
  };
  double w = 0, h = 0, w0 = 0, h0 = 0;
  stance(test::loadTestScenario("trot-in-place", {"camera.enabled=false"}), w, h);
  stance(app::loadScenario("trot-in-place", {"camera.enabled=false", "robot.name=hyqreal_gen3"}), w0, h0);
  return paper_dv * (w / w0) * std::sqrt(h0 / h);
}

TEST(ScenarioFaults, ALateralKickOf1MpsWhileTrottingDoesNotTopple) {
  // 1 m/s (140 N s on the paper's robot; on the B1 0.73 m/s, 1.8 deg of tilt; at 1 m/s it tilts 14.8 deg) at 5 s into
  // trot-in-place (the largest level): the trot absorbs it, no fall, no damping.
  const double dv = lateralKick(1.0);
  const auto r = runInto("trot-in-place", {"camera.enabled=false", "scenario.duration_s=8",
                                           "faults.world.kicks=[{start_s: 5.0, delta_v_mps: [0, " + std::to_string(dv) + ", 0]}]"},
                         "trot_kick");
  EXPECT_FALSE(r.summary["fell"].get<bool>());
  EXPECT_EQ(r.summary["metrics"]["supervisor"], "none");
  EXPECT_EQ(r.summary["mujoco_warnings"].get<int>(), 0);
  const double mass = 140.0 * test::massRatio();  // the impulse is the robot's mass x dv
  EXPECT_NEAR(r.summary["faults"]["world"]["kicks"][0]["impulse_ns"].get<double>(), mass * dv, 10 * test::massRatio());
  // A kick counts as a disturbance for `recovered`: 2 s after it the trunk is back to the commanded motion
  // (|v - v_cmd| < 0.3 m/s, tilt < 5 deg).
  ASSERT_TRUE(r.summary["metrics"].contains("recovered")) << r.summary["metrics"].dump(2);
  EXPECT_TRUE(r.summary["metrics"]["recovered"].get<bool>()) << r.summary["metrics"].dump(2);
  EXPECT_LT(r.summary["metrics"]["speed_error_after_push_mps"].get<double>(), 0.3);
  EXPECT_TRUE(r.success) << r.summary.dump(2);
}

// ---- Model mismatch with the camera (issue 11) ------------------------------------------------------------------
// The controller keeps its nominal model; the world's robot has a 10% heavier trunk with 10% less inertia, its
// centre of mass 2 cm forward, 10% heavier legs and an unmodelled 0.1 kg on the arm's flange. The payload is
// smaller than the 0-2 kg on purpose (docs/reliability.md): the paper's Shelbow holds the wrist with
// 50 N/m, so an unmodelled mass m sags it by m g / K (2 cm per 0.1 kg, 0.39 m for 2 kg); from 0.25 kg the
// three wrist joints no longer bring the bottle's features below 0.15 while trotting.
const std::vector<std::string> kModelMismatch = {
    "faults.model.trunk_mass_scale=1.1", "faults.model.trunk_inertia_scale=0.9",
    "faults.model.com_offset_m=[0.02, 0, 0]", "faults.model.leg_mass_scale=1.1", "faults.model.arm_payload_kg=0.1"};

TEST(ScenarioFaults, VisualServoTrotKeepsTheBottleInViewWithTheModelMismatches) {
  const auto r = runInto("visual-servo-trot", kModelMismatch, "vst_model");
  EXPECT_TRUE(r.success) << r.summary["checks"].dump();
  EXPECT_EQ(r.summary["faults"]["model"]["arm_payload_kg"], 0.1);
  EXPECT_EQ(r.summary["mujoco_warnings"].get<int>(), 0);
  EXPECT_EQ(test::monitorViolations(r.summary), "");
}

TEST(ScenarioFaults, SagBottleGraspsTheBottleWithTheModelMismatches) {
  const auto r = runInto("sag-bottle", kModelMismatch, "sag_model");
  EXPECT_TRUE(r.success) << r.summary["checks"].dump();
  EXPECT_EQ(r.summary["mujoco_warnings"].get<int>(), 0);
  EXPECT_EQ(test::monitorViolations(r.summary), "");
}

// ---- Camera faults in the SAG (issue 11) ------------------------------------------------------------------------
TEST(ScenarioFaults, SagBottleGraspsWith20PercentOfTheFramesDroppedAnd100msMoreLatency) {
  // A fifth of the frames lost (on top of none) and 133 ms from capture to delivery instead of 33 ms: the
  // missing frames are held, then the servo decays (vision/frame_timing.h); the tree still finds, approaches and
  // grasps the bottle.
  const auto r = runInto("sag-bottle", {"faults.camera.drop_probability=0.2", "faults.camera.latency_s=0.1"},
                         "sag_camera");
  EXPECT_TRUE(r.success) << r.summary["checks"].dump();
  const auto& cf = r.summary["camera_frames"];
  const double captured = cf["captured"].get<double>();
  // 20% of about 1000 frames: 200 +- 13 (1 sigma); 5 sigma bounds.
  EXPECT_NEAR(cf["dropped"].get<double>() / captured, 0.2, 5 * std::sqrt(0.2 * 0.8 / captured));
  EXPECT_EQ(r.summary["mujoco_warnings"].get<int>(), 0);
  EXPECT_EQ(test::monitorViolations(r.summary), "");
}
