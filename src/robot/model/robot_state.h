// The estimated robot state the controllers see. The simulator (or a real robot's estimator) fills it;
// controllers never read the simulator's data.
#pragma once

#include <array>
#include <cmath>

#include <Eigen/Dense>

#include "robot/model/robot_layout.h"

namespace sag {

using JointVector = Eigen::Matrix<double, kNumJoints, 1>;
// One command per actuator, kActuatorNames order: joint torques [N m], gripper tendon force [N].
using ActuatorVector = Eigen::Matrix<double, kNumActuators, 1>;

// The 2F-85-like gripper's status register (Robotiq's gOBJ, gPR, gPO, gCU): its own controller detects an
// object from the fingers stalling short of the requested opening; there is no contact sensor.
struct GripperStatus {
  enum class Motion {
    Moving,                  // towards the requested opening (gOBJ 0)
    StoppedOnObjectOpening,  // stopped by something while opening (gOBJ 1)
    StoppedOnObjectClosing,  // stopped by something while closing: an object is held (gOBJ 2)
    AtRequestedPosition,     // at the requested opening, nothing in the way (gOBJ 3)
  } motion = Motion::Moving;
  double requested_opening_m = NAN;  // the request's echo (NaN: none yet) [m]
  double opening_m = 0;            // the opening between the pads [m]
  double effort_n = 0;             // the motor's effort (tendon force, positive opens) [N]
};

// The gripper's request (Robotiq's rPR, rSP, rFR), in SI units.
struct GripperRequest {
  double opening_m = 0.085;  // the opening between the pads to go to, 0 (closed) .. 0.085 [m]
  double speed_mps = 0.15;   // the pads' speed, 0.02 .. 0.15 [m/s]
  double force_n = 20;       // the force limit, and the squeeze on an object, 0 .. 235 [N]
};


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
  // Foot contact (kLegNames order): true when the foot carries load. HyQReal has no foot sensor: in the robot's
  // state this is its contact estimator's (estimation/contact_estimator.h); in the simulation's record, the truth.
  std::array<bool, kNumLegs> foot_contact{};
  // The magnitude of the ground-reaction force on each foot [N] (the supervisor's foot_force monitor): in the
  // robot's state estimated from the leg's joint torques, in the record the simulator's contact force.
  std::array<double, kNumLegs> foot_force_n{};
  GripperStatus gripper;  // the gripper's status register
};

}  // namespace sag
