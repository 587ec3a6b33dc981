// ShelbowImpedance (paper, eq. 6): the first four Gen3 joints render a spring-damper on the wrist point,
// errors in the horizontal frame, plus the arm's gravity/Coriolis torques h_sh of the full floating-base model:
//   tau_sh = J_sh^T [K_p^sh (x_wr^d - x_wr) + K_d^sh (xd_wr^d - xd_wr)] + h_sh.
// J_sh (3x4) is the position Jacobian of WR w.r.t. J1-J4 expressed in the horizontal frame. Four joints for a
// 3-D task leave one redundant DoF (the elbow's self-motion): a weak joint-space posture term in the null space
// of J_sh^T keeps it from drifting (not in the paper; it does not change the Cartesian behaviour).
#pragma once

#include <Eigen/Dense>

#include "robot/arm/arm_types.h"
#include "common/pinv.h"
#include "robot/model/robot_model.h"

namespace sag::arm {

struct ShelbowParams {
  Eigen::Vector3d kp{200, 50, 50};  // K_p^sh, HF x y z [N/m] (paper: 50 on y and z)
  Eigen::Vector3d kd{20, 5, 5};     // K_d^sh [N s/m] (paper: 5 on y and z)
  double null_kp = 5.0;             // posture term in the null space [N m/rad]
  double null_kd = 1.0;             // [N m s/rad]
  Eigen::Matrix<double, 4, 1> q_null = Eigen::Matrix<double, 4, 1>::Zero();  // J1..J4 posture [rad]
  DampingParams damping;
};

struct ShelbowState {
  Eigen::Vector3d x_hf = Eigen::Vector3d::Zero();   // wrist position, HF [m]
  Eigen::Vector3d xd_hf = Eigen::Vector3d::Zero();  // wrist velocity relative to the HF [m/s]
  Eigen::Vector3d force_hf = Eigen::Vector3d::Zero();  // the impedance force [N]
};

// Writes J1..J4 torques (tau indices kArmJoint..kArmJoint+3). Allocation-free.
void shelbowImpedance(const RobotModel& model, const RobotState& s, const ShelbowParams& p,
                      const ArmReference& ref, ActuatorVector& tau, ShelbowState* out = nullptr);

}  // namespace sag::arm
