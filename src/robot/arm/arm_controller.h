// ArmController: the kinematically decoupled arm of the paper (Sec. II-D) and its baseline.
//   Impedance (the paper): Shelbow (J1-J4) Cartesian impedance on the wrist point (eq. 6) + the wrist (J5-J7)
//     either in end-effector Cartesian impedance (eq. 7) or joint impedance (eq. 8).
//   Velocity (baseline, the paper's point of comparison): a stiff velocity-controlled arm. All seven joints
//     track qd_d = J_e^+ [v_d + k_p (x_d - x); k_r e_o] (damped pseudo-inverse, end-effector pose in the HF),
//     integrated and servoed by stiff joint loops, as an industrial arm in velocity mode does.
//     While the IBVS drives the whole arm (ref.full_arm), the same stiff loops servo q^d, qd^d of the IBVS.
//   FullArmIbvs (the ablation's middle configuration, not the paper): the IBVS twist through all seven joints
//     (ref.full_arm), each in the joint impedance of eq. 8 with full_arm gains (defaults.yaml: 100 N m/rad on
//     every joint, damping 20 on J1-J4 and the wrist's 5 on J5-J7); without a full-arm reference (Search,
//     Grasp), exactly the Impedance mode.
//   Hold: joint PD + gravity compensation (a parked arm).
// Torques are saturated at the actuator limits; the count is kept. Allocation-free after construction.
#pragma once

#include "robot/arm/arm_types.h"
#include "robot/arm/gripper.h"
#include "robot/arm/shelbow_impedance.h"
#include "robot/arm/wrist_control.h"
#include "common/pinv.h"
#include "robot/model/robot_model.h"

namespace sag::arm {

enum class ArmMode { Hold, Impedance, Velocity, FullArmIbvs };

struct VelocityBaselineParams {
  double k_pos = 5.0, k_rot = 5.0;  // task-space gains [1/s]
  Eigen::Matrix<double, kNumArmJoints, 1> kp = (Eigen::Matrix<double, kNumArmJoints, 1>() << 2000, 2000, 2000, 2000,
                                                500, 500, 500).finished();  // joint servo [N m/rad]
  Eigen::Matrix<double, kNumArmJoints, 1> kd = (Eigen::Matrix<double, kNumArmJoints, 1>() << 60, 60, 60, 60, 15, 15,
                                                15).finished();  // [N m s/rad]
  DampingParams damping;
};

// Eq. 8 on all seven joints: tau = K_p (q^d - q) + K_d (qd^d - qd) + h_a.
struct FullArmJointParams {
  Eigen::Matrix<double, kNumArmJoints, 1> kp = Eigen::Matrix<double, kNumArmJoints, 1>::Constant(100);  // [N m/rad]
  Eigen::Matrix<double, kNumArmJoints, 1> kd = Eigen::Matrix<double, kNumArmJoints, 1>::Constant(5);  // [N m s/rad] (defaults.yaml: 20 on J1-J4)
};

struct ArmParams {
  ArmMode mode = ArmMode::Hold;
  ShelbowParams shelbow;        // nominal gains (ArmGains::Nominal)
  ShelbowParams shelbow_stiff;  // ArmGains::Stiff: the same with stiffer springs and dampers
  WristCartesianParams wrist_cartesian;
  WristJointParams wrist_joint;
  VelocityBaselineParams velocity;
  FullArmJointParams full_arm;
  GripperParams gripper;
  JointVector hold_q = JointVector::Zero(), hold_kp = JointVector::Zero(), hold_kd = JointVector::Zero();
};

struct ArmTelemetry {
  ShelbowState shelbow;
  Eigen::Vector3d ee_hf = Eigen::Vector3d::Zero();       // end-effector position, HF
  Eigen::Vector3d ee_err_hf = Eigen::Vector3d::Zero();   // eq. 7 position error
  long saturated = 0;                                    // torque entries clamped so far
};

class ArmController {
 public:
  explicit ArmController(const ArmParams& p) : p_(p), gripper_(p.gripper) {}
  // (model, state, arm reference) => (seven arm torques, eq. 6-8, into tau; the gripper's request).
  // Allocation-free.
  void update(const RobotModel& model, const RobotState& s, const ArmReference& ref, double dt,
              ActuatorVector& tau);
  const ArmTelemetry& telemetry() const { return tel_; }
  const Gripper& gripper() const { return gripper_; }
  const GripperRequest& gripperRequest() const { return gripper_req_; }
  const ArmParams& params() const { return p_; }

 private:
  void velocityBaseline(const RobotModel& model, const RobotState& s, const ArmReference& ref, double dt,
                        ActuatorVector& tau);
  ArmParams p_;
  Gripper gripper_;
  GripperRequest gripper_req_;
  ArmTelemetry tel_;
  Eigen::Matrix<double, kNumArmJoints, 1> q_servo_ = Eigen::Matrix<double, kNumArmJoints, 1>::Zero();
  Eigen::Matrix<double, kNumArmJoints, 1> q_prev_ = Eigen::Matrix<double, kNumArmJoints, 1>::Zero();  // last tick's
  bool servo_init_ = false;
};

// The wrist point, end-effector position/rotation and wrist joints of posture q in the horizontal frame
// (the trunk frame at zero roll/pitch): the arm's home reference.
ArmReference homeReference(const RobotModel& model, const JointVector& q);

}  // namespace sag::arm
