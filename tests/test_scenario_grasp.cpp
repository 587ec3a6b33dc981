// Grasp (paper, Sec. III-C) in the real physics: the standing robot (trunk controller, four feet down, gait never
// started) takes the 0.4 kg bottle from the 0.50 m stool from above with the impedance arm (Shelbow eq. 6 on the
// wrist point, wrist eq. 7 on the TCP), lifts it and holds it. The pipeline is built from the components (not
// src/app); the grasp pose comes from behavior/sag_motion.h and the bottle's true position; everything acts
// through torques and contacts.
#include <gtest/gtest.h>

#include <algorithm>
#include <functional>

#include "app/scenario.h"
#include "robot/robot.h"
#include "support/pipeline.h"
#include "robot/arm/arm_controller.h"
#include "robot/model/robot_description.h"
#include "robot/behavior/sag_motion.h"
#include "common/math.h"
#include "robot/locomotion/locomotion_controller.h"
#include "robot/model/robot_model.h"
#include "sim/gripper_driver.h"
#include "sim/world.h"

using namespace sag;
namespace bh = sag::behavior;

namespace {

// The test robot's sag-bottle scenario (support/test_robot.h): its model, posture, gains and SAG geometry.
const app::Scenario& scenario() {
  static const app::Scenario s = test::loadTestScenario("sag-bottle", {"camera.enabled=false"});
  return s;
}

// Standing: the robot's legs as it starts (robot.leg_joints), the arm at "home", the gripper open.
JointVector homeJoints() {
  const RobotDescription& robot = scenario().robot.robot;
  JointVector q = scenario().sim.q_init;
  const auto home = robot.armSlots(robot.postures.at("home"));
  for (int j = 0; j < kNumArmJoints; ++j) q[kArmJoint + j] = home[j];
  q.segment<kNumGripperJoints>(kGripperJoint).setConstant(0.0425);  // open (the 2F-85's stroke, both robots)
  return q;
}

// The product's own parameters: the locomotion of config/defaults.yaml (with the robot's robot.yaml), and the arm
// as the SAG tree's Grasp drives it (impedance, the stiff Shelbow gains arm.shelbow_stiff_kp/kd: the Grasp is open
// loop, a stiffer Shelbow than the Approach's holds the 3.9 N bottle within ~7 mm; the wrist (eq. 7) at its
// defaults).
locomotion::LocomotionParams standingParams(RobotModel& model, const JointVector& q0) {
  locomotion::LocomotionParams p = scenario().robot.wbc.locomotion;
  p.nominal_feet_hf = locomotion::nominalFeet(model, q0);
  return p;
}

arm::ArmParams graspArmParams(const JointVector& q0) {
  arm::ArmParams p = scenario().robot.wbc.arm;
  p.shelbow = p.shelbow_stiff;
  p.shelbow.q_null = q0.segment<kNumShelbowJoints>(kArmJoint);
  return p;
}

struct StandingRobot {
  sim::World world{scenario().sim.scene_path, scenario().robot.robot};
  RobotModel model{scenario().robot.robot};
  JointVector q0 = homeJoints();
  std::unique_ptr<locomotion::LocomotionController> loco;
  std::unique_ptr<arm::ArmController> arm;
  sim::GripperDriver gripper;  // the 2F-85's own controller
  locomotion::BaseCommand cmd = scenario().robot.behaviour.script.command;  // its standing height, pitch 0
  double min_base_height = 1e9;

  explicit StandingRobot(const Eigen::Vector2d& stool_xy) {
    world.setStaticBodyPosition("stool", Eigen::Vector3d(stool_xy.x(), stool_xy.y(), 0.0));
    world.setFreeBodyPosition("bottle", Eigen::Vector3d(stool_xy.x(), stool_xy.y(), 0.60));
    world.setBasePose(scenario().sim.base_position, 0.0);
    world.setJointPositions(q0);
    world.forward();
    loco = std::make_unique<locomotion::LocomotionController>(standingParams(model, q0));
    arm = std::make_unique<arm::ArmController>(graspArmParams(q0));
  }
  Eigen::Vector3d bottle() const {
    const mjtNum* p = world.data()->xpos + 3 * world.bodyId("bottle");
    return Eigen::Vector3d(p[0], p[1], p[2]);
  }
  // Runs `seconds` of 1 kHz ticks; ref(t) with t from the start of this call.
  void run(double seconds, const std::function<arm::ArmReference(double)>& ref,
           const std::function<void(const sim::Measurements&)>& each = nullptr) {
    const double t0 = world.time(), dt = world.timestep();
    for (int k = 0; k < static_cast<int>(seconds / dt); ++k) {
      sim::Measurements meas = world.measure();
      meas.state.gripper = gripper.status();
      model.update(meas.state);
      ActuatorVector tau = loco->update(model, meas.state, cmd, dt);
      arm->update(model, meas.state, ref(meas.state.time_s - t0), dt, tau);
      tau[kGripperActuator] =
          gripper.update(arm->gripperRequest(), meas.state.q[kGripperJoint], meas.state.qd[kGripperJoint], dt);
      world.setCommand(tau);
      world.step();
      min_base_height = std::min(min_base_height, model.basePosition().z());
      if (each) each(world.measure());
    }
  }
};

std::function<arm::ArmReference(double)> blend(const bh::ArmPose& a, const bh::ArmPose& b, double T,
                                               arm::GripperCommand g) {
  return [=](double t) { return bh::cartesianReference(bh::blendPoses(a, b, t, T), g); };
}

}  // namespace

TEST(ScenarioGrasp, TakesTheBottleFromTheStoolFromAboveAndHoldsIt10cmAboveTheSeat) {
  // The robot's SAG geometry from its model (deriveArmGeometry: the mount, the shoulder, the wrist point to TCP).
  behavior::SagParams sag = scenario().robot.behaviour.tree.sag;
  deriveArmGeometry(scenario().robot, sag);
  bh::GraspParams gp = sag.grasp;
  // The stool sag.grasp_distance_m ahead of the trunk origin (the paper's robot: 0.90 m; closer than ~0.78 m its
  // seat touches the Gen3 base) and 5 cm to the left; the bottle's centre 0.10 m above the seat.
  StandingRobot r(Eigen::Vector2d(sag.grasp_distance_m, 0.05));
  const auto open = arm::GripperCommand::Open, close = arm::GripperCommand::Close;
  const arm::ArmReference home_ref = arm::homeReference(r.model, r.q0);
  const bh::ArmPose home{home_ref.wrist_pos_hf, home_ref.ee_pos_hf, home_ref.ee_rot_hf};
  r.run(1.0, blend(home, home, 1.0, open));  // the feet settle
  const double bottle_z0 = r.bottle().z();

  // The grasp from above, TCP 7 cm above the bottle's centre; the model's wrist-to-TCP length is the home pose's.
  EXPECT_NEAR(gp.tcp_length_m, (home.ee_hf - home.wrist_hf).norm(), 1e-3);
  // Eq. 11 on the grasp point, in the base frame (level: the shoulder's HF place), as LeanTrunk: the paper's robot
  // leans ~0.15 rad nose down.
  const Eigen::Vector3d grasp_point_b = r.model.baseRotation().transpose() * (r.bottle() - r.model.basePosition()) +
                                        Eigen::Vector3d(0, 0, gp.grasp_height_m);
  r.cmd.pitch = bh::basePitchCommand(bh::graspBasePitch(grasp_point_b, gp.shoulder_hf));
  if (test::testRobot().empty()) {
    EXPECT_GT(r.cmd.pitch, 0.1);
  }
  r.run(1.0, blend(home, home, 1.0, open));
  EXPECT_NEAR(pitchOf(r.model.baseRotation()), r.cmd.pitch, 0.02);

  // The grasp pose from the bottle's true position, once (open loop from here on).
  const bh::ArmPose grasp = bh::graspPose(gp, r.model.toHorizontal(r.bottle()));
  const bh::ArmPose pre = bh::preGraspPose(gp, grasp), lift = bh::liftPose(gp, grasp);
  const bh::ArmPose carry = bh::carryPose(gp, lift);
  r.run(2.5, blend(home, pre, 2.0, open));
  r.run(2.0, blend(pre, grasp, 1.5, open));
  // The TCP reached the bottle: within 3 mm of the point 7 cm above its centre.
  r.model.update(r.world.measure().state);
  const Eigen::Vector3d tcp_err = r.model.toHorizontal(r.model.eePosition()) -
                                  (r.model.toHorizontal(r.bottle()) + Eigen::Vector3d(0, 0, gp.grasp_height_m));
  EXPECT_LT(tcp_err.norm(), 0.003) << tcp_err.transpose();

  r.run(0.6, blend(grasp, grasp, 1.0, close));
  EXPECT_TRUE(r.arm->gripper().holding()) << arm::toString(r.arm->gripper().state());
  r.cmd.pitch = 0.0;  // "the base adjusts its pitch" while the arm lifts
  r.run(1.8, blend(grasp, lift, 1.5, close));
  r.run(2.3, blend(lift, carry, 2.0, close));

  // Held for 2 s: both pads press on it and it stays >= 10 cm above where it stood on the seat.
  double min_lift = 1e9, min_pad = 1e9;
  r.run(2.0, blend(carry, carry, 1.0, close), [&](const sim::Measurements& m) {
    min_lift = std::min(min_lift, r.bottle().z() - bottle_z0);
    min_pad = std::min({min_pad, m.pad_force_n[0], m.pad_force_n[1]});
  });
  EXPECT_GE(min_lift, 0.10);
  // Each pad presses with about half the 100 N grip force (a few newtons are the least that holds 0.4 kg).
  EXPECT_GT(min_pad, 20.0);
  EXPECT_TRUE(r.arm->gripper().holding());
  // The trunk controller kept the robot standing, and MuJoCo never had to reset the state.
  EXPECT_GT(r.min_base_height, r.cmd.height - 0.02);
  EXPECT_LT(tiltOf(r.model.baseRotation()), 0.02);
  EXPECT_EQ(r.world.warnings().total, 0) << r.world.warnings().text;
}
