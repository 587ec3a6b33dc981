#include "robot/arm/gripper.h"

#include <algorithm>

namespace sag::arm {

const char* toString(GripperState s) {
  switch (s) {
    case GripperState::Open: return "open";
    case GripperState::Moving: return "moving";
    case GripperState::Holding: return "holding";
    case GripperState::ClosedEmpty: return "closed_empty";
  }
  return "unknown";
}

double Gripper::update(GripperCommand cmd, const RobotState& s) {
  const double opening = s.q[kGripperJoint];  // per finger [m]
  const double speed = std::abs(s.qd[kGripperJoint]);
  const bool both = s.pad_force_n[0] > p_.contact_threshold_n && s.pad_force_n[1] > p_.contact_threshold_n;
  // The tendon force that moves each finger at speed_mps along `dir` (+1 opens): each finger gets half of it.
  auto travel = [&](double dir, double f_max) {
    const double v = dir * s.qd[kGripperJoint];  // speed in the wanted direction
    const double per_finger = p_.finger_damping * p_.speed_mps + p_.speed_gain * (p_.speed_mps - v);
    return dir * std::clamp(2.0 * per_finger, 0.0, std::min(f_max, p_.max_force_n));
  };
  if (cmd == GripperCommand::Open) {
    state_ = opening > 0.04 ? GripperState::Open : GripperState::Moving;
    return travel(+1.0, p_.open_force_n);
  }
  if (both && opening > p_.empty_opening_m && speed < 0.01) {
    state_ = GripperState::Holding;
  } else if (!both && opening <= p_.empty_opening_m) {
    state_ = GripperState::ClosedEmpty;
  } else if (state_ != GripperState::Holding || !both) {
    state_ = GripperState::Moving;
  }
  if (both) return -std::clamp(p_.grip_force_n, 0.0, p_.max_force_n);  // on the object: squeeze
  return travel(-1.0, p_.grip_force_n);
}

}  // namespace sag::arm
