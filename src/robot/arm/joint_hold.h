// Arm joint hold: tau = h_a + Kp (q_d - q) - Kd qd, with the arm's gravity/Coriolis h_a from the full
// floating-base model. Holds the arm in a posture while the Cartesian impedance controllers are not used.
#pragma once

#include "robot/model/robot_model.h"
#include "robot/model/robot_state.h"

namespace sag::arm {

inline void holdArmJoints(const RobotModel& model, const RobotState& s, const JointVector& q_des,
                          const JointVector& kp, const JointVector& kd, ActuatorVector& tau) {
  for (int j = kArmJoint; j < kArmJoint + kNumArmJoints; ++j) {
    tau[j] = model.h()[6 + j] + kp[j] * (q_des[j] - s.q[j]) - kd[j] * s.qd[j];
  }
}

}  // namespace sag::arm
