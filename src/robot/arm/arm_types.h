// Plain data shared by the arm controllers (paper, Sec. II-D). References are in the horizontal frame (HF):
// origin at the trunk, z up, x along the trunk heading.
#pragma once

#include <Eigen/Dense>

#include "robot/model/robot_layout.h"

namespace sag::arm {

// How the last three joints are driven.
enum class WristMode {
  Cartesian,  // eq. 7: end-effector position (and roll) impedance, used in Search
  Joint,      // eq. 8: joint impedance on q_wr^d, qd_wr^d, used when vision is active
};

enum class GripperCommand { Open, Close };

// Which Shelbow gains render the impedance of eq. 6: the nominal ones (arm.shelbow_kp/kd, the paper's
// Approach gains) or the stiff ones (arm.shelbow_stiff_kp/kd) of the open-loop motions (Search paths, Grasp).
enum class ArmGains { Nominal, Stiff };

struct ArmReference {
  // Shelbow, eq. 6: the wrist point WR.
  Eigen::Vector3d wrist_pos_hf = Eigen::Vector3d::Zero();  // [m]
  Eigen::Vector3d wrist_vel_hf = Eigen::Vector3d::Zero();  // [m/s]
  WristMode wrist_mode = WristMode::Joint;
  // Wrist, eq. 7: end-effector (TCP) position, and the direction its camera roll keeps (HF).
  Eigen::Vector3d ee_pos_hf = Eigen::Vector3d::Zero();
  Eigen::Vector3d ee_vel_hf = Eigen::Vector3d::Zero();
  Eigen::Matrix3d ee_rot_hf = Eigen::Matrix3d::Identity();  // only its roll about the tool axis is held
  // Wrist, eq. 8.
  Eigen::Vector3d q_wr = Eigen::Vector3d::Zero();   // J5..J7 [rad]
  Eigen::Vector3d qd_wr = Eigen::Vector3d::Zero();  // [rad/s]
  GripperCommand gripper = GripperCommand::Open;
  ArmGains gains = ArmGains::Nominal;
  // Full-arm servo (the ablation's full_arm_ibvs and velocity modes, not the paper): while set, all seven
  // joints follow q^d, qd^d integrated from the IBVS through the whole arm (eq. 10 over J1-J7), and the
  // wrist point and end-effector references above are not used. Set by the whole-body controller.
  bool full_arm = false;
  Eigen::Matrix<double, kNumArmJoints, 1> q_arm = Eigen::Matrix<double, kNumArmJoints, 1>::Zero();   // [rad]
  Eigen::Matrix<double, kNumArmJoints, 1> qd_arm = Eigen::Matrix<double, kNumArmJoints, 1>::Zero();  // [rad/s]
};

}  // namespace sag::arm
