// The 2F-85-like gripper holds a 0.4 kg bottle by friction (real finger contacts), and drops it when open.
#include <gtest/gtest.h>

#include "app/scenario.h"
#include "app/simulation.h"
#include "robot/arm/gripper.h"
#include "robot/locomotion/posture_controller.h"
#include "robot/model/robot_model.h"
#include "sim/world.h"

using namespace sag;

namespace {

// Stands the robot with the arm at home, puts the bottle upright between the open pads, applies the
// gripper force and returns the bottle's drop relative to the TCP after `seconds`.
double bottleSlipAfter(double gripper_force_n, double seconds, arm::Gripper* gripper = nullptr,
                       bool with_bottle = true, double* max_finger_speed = nullptr, double* closed_at_s = nullptr) {
  auto s = app::loadScenario("stand", {});
  sim::World world(s.sim.scene_path);
  app::setUpWorld(s, world);
  RobotModel model(robotModelPath());
  model.update(world.measure().state);
  const Eigen::Vector3d tcp = model.eePosition();
  world.setFreeBodyPosition("bottle", with_bottle ? tcp : Eigen::Vector3d(3.0, 3.0, 0.2));
  world.forward();
  locomotion::PostureParams p = s.robot.wbc.posture;
  p.gripper_force_n = gripper_force_n;
  locomotion::PostureController controller(p);
  const int bottle = world.bodyId("bottle");
  const int n = static_cast<int>(seconds / world.timestep());
  for (int k = 0; k < n; ++k) {
    const RobotState st = world.measure().state;
    model.update(st);
    ActuatorVector tau = controller.compute(model, st);
    if (gripper) {
      tau[kGripperActuator] = gripper->update(arm::GripperCommand::Close, st);
      EXPECT_LE(std::fabs(tau[kGripperActuator]), arm::GripperParams{}.max_force_n);
    }
    world.setCommand(tau);
    world.step();
    if (max_finger_speed) *max_finger_speed = std::max(*max_finger_speed, std::fabs(st.qd[kGripperJoint]));
    if (closed_at_s && *closed_at_s < 0 && gripper && gripper->state() != arm::GripperState::Moving) {
      *closed_at_s = st.time_s;
    }
  }
  EXPECT_EQ(world.warnings().total, 0);
  const mjtNum* pb = world.data()->xpos + 3 * bottle;
  return model.eePosition().z() - pb[2];
}

}  // namespace

TEST(Gripper, Closing100NHoldsA0p4kgBottle) {
  // Needed: 2 mu N >= m g -> N >= 0.4 * 9.81 / (2 * 1.0) ~ 2 N per pad; 100 N tendon force gives 50 N.
  const double slip = bottleSlipAfter(-100.0, 2.0);
  EXPECT_LT(std::fabs(slip), 0.01);
}

TEST(Gripper, AnOpenGripperDropsTheBottle) {
  // Free fall for 0.3 s is 0.44 m; the bottle lands on the floor ~0.9 m below the TCP.
  EXPECT_GT(bottleSlipAfter(+20.0, 0.5), 0.3);
}

TEST(Gripper, DetectsTheGraspFromBothPadContacts) {
  // The bottle (radius 33 mm) starts between the open pads (42.5 mm) and falls freely until they reach it: 9.5 mm
  // at 0.15 m/s is 63 ms, 0.5 g t^2 = 2 cm; with the pads' first slip, at most 4 cm below the TCP.
  arm::Gripper g(arm::GripperParams{});
  EXPECT_LT(std::fabs(bottleSlipAfter(0.0, 1.0, &g)), 0.04);
  EXPECT_EQ(g.state(), arm::GripperState::Holding);
}

TEST(Gripper, ClosingOnNothingIsReportedEmpty) {
  arm::Gripper g(arm::GripperParams{});
  bottleSlipAfter(0.0, 1.0, &g, /*with_bottle=*/false);
  EXPECT_EQ(g.state(), arm::GripperState::ClosedEmpty);
  EXPECT_FALSE(g.holding());
}

// The 2F-85 travels at a set speed (facts 3: 20-150 mm/s), then squeezes: closing from fully open (42.5 mm per
// finger) on nothing takes 42.5 / 150 = 0.28 s at 0.15 m/s, never faster than the facts' 150 mm/s (+5% for the
// speed loop's overshoot).
TEST(Gripper, FingersTravelAtTheTwoF85sSpeed) {
  arm::Gripper g(arm::GripperParams{});
  double v_max = 0, closed_at = -1;
  bottleSlipAfter(0.0, 1.0, &g, /*with_bottle=*/false, &v_max, &closed_at);
  EXPECT_EQ(g.state(), arm::GripperState::ClosedEmpty);
  EXPECT_LE(v_max, 0.15 * 1.05);
  EXPECT_GT(v_max, 0.15 * 0.9);
  EXPECT_NEAR(closed_at, (0.0425 - arm::GripperParams{}.empty_opening_m) / 0.15, 0.05);
}
