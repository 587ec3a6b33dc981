// Gripper: open/close the 2F-85-like gripper with a force limit, and detect a grasp from the pad contacts.
#pragma once

#include "arm/arm_types.h"
#include "model/robot_state.h"

namespace sag::arm {

struct GripperParams {
  double open_force_n = 20;         // tendon force that opens and keeps open [N]
  double grip_force_n = 100;        // closing force [N] (2F-85: 20-235 N)
  double max_force_n = 235;         // never more than this [N]
  double contact_threshold_n = 2;   // a pad touches when it feels this much [N]
  double empty_opening_m = 0.003;   // closed to this opening with no contact: nothing in the hand [m]
};

enum class GripperState { Open, Moving, Holding, ClosedEmpty };
const char* toString(GripperState s);

class Gripper {
 public:
  explicit Gripper(const GripperParams& p) : p_(p) {}
  // (open/close, pad contacts) => (tendon force, positive opens, within +-max_force_n).
  double update(GripperCommand cmd, const RobotState& s);
  GripperState state() const { return state_; }
  bool holding() const { return state_ == GripperState::Holding; }

 private:
  GripperParams p_;
  GripperState state_ = GripperState::Open;
};

}  // namespace sag::arm
