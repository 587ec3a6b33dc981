// The estimated robot state the controllers see. The simulator (or a real robot's estimator) fills it;
// controllers never read the simulator's data.
#pragma once

#include <array>

#include <Eigen/Dense>

#include "robot/model/robot_layout.h"

namespace sag {

using JointVector = Eigen::Matrix<double, kNumJoints, 1>;
// One command per actuator, kActuatorNames order: joint torques [N m], gripper tendon force [N].
using ActuatorVector = Eigen::Matrix<double, kNumActuators, 1>;

struct RobotState {
  double time_s = 0;
  Eigen::Vector3d base_pos = Eigen::Vector3d::Zero();  // trunk origin, world [m]
  Eigen::Quaterniond base_quat = Eigen::Quaterniond::Identity();  // world <- trunk
  // As an estimator delivers it: linear velocity in the world frame, angular velocity in the trunk frame
  // (what the IMU gyro measures). RobotModel converts to the controllers' convention in one place.
  Eigen::Vector3d base_linvel_world = Eigen::Vector3d::Zero();  // [m/s]
  Eigen::Vector3d base_angvel_body = Eigen::Vector3d::Zero();   // [rad/s]
  JointVector q = JointVector::Zero();   // kJointNames order [rad, m]
  JointVector qd = JointVector::Zero();  // [rad/s, m/s]
  // Foot contact sensors (kLegNames order): true when the foot carries load.
  std::array<bool, kNumLegs> foot_contact{};
  // Foot load cells: the magnitude of the contact force on each foot [N] (the supervisor's foot_force monitor).
  std::array<double, kNumLegs> foot_force_n{};
  // Gripper pad contact sensors: normal force on the left and right pad [N].
  std::array<double, kNumGripperJoints> pad_force_n{};
};

}  // namespace sag
