// The wrist (J5-J7) controllers of the paper.
//  Eq. 7 (Search): end-effector Cartesian impedance through the wrist Jacobian J_wr (last three columns of
//    J_{e,a}), HF errors: tau_wr = J_wr^T [K_pc (x_e^d - x_e) + K_dc (xd_e^d - xd_e)] + h_wr. The TCP lies on
//    the J7 axis, so position alone leaves the camera roll free; a rotational spring about the tool axis holds
//    it (the paper keeps "the roll and the pitch of the end-effector fixed" in Search).
//  Eq. 8 (vision): joint impedance tau_wr = K_pj (q_wr^d - q_wr) + K_dj (qd_wr^d - qd_wr) + h_wr.
#pragma once

#include <Eigen/Dense>

#include "robot/arm/arm_types.h"
#include "robot/model/robot_model.h"

namespace sag::arm {

struct WristCartesianParams {
  Eigen::Vector3d kpc{300, 300, 300};  // K_pc^wr, HF [N/m]
  Eigen::Vector3d kdc{10, 10, 10};     // K_dc^wr [N s/m]
  double k_roll = 5.0;                 // about the tool axis [N m/rad]
  double d_roll = 0.3;                 // [N m s/rad]
};

struct WristJointParams {
  Eigen::Vector3d kpj{100, 100, 100};  // K_pj^wr [N m/rad] (paper: 100)
  Eigen::Vector3d kdj{5, 5, 5};        // K_dj^wr [N m s/rad] (paper: 5)
};

// Write J5..J7 torques. Allocation-free.
void wristCartesianImpedance(const RobotModel& model, const WristCartesianParams& p, const ArmReference& ref,
                             ActuatorVector& tau, Eigen::Vector3d* ee_err_hf = nullptr);
void wristJointImpedance(const RobotModel& model, const RobotState& s, const WristJointParams& p,
                         const ArmReference& ref, ActuatorVector& tau);

}  // namespace sag::arm
