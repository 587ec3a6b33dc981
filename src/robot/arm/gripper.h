// Gripper: open/close the 2F-85-like gripper with a force limit, and detect a grasp from the pad contacts.
// As the 2F-85 does, the fingers travel at a set speed (facts 3: 20-150 mm/s) and only squeeze with the grip
// force once both pads touch: a speed loop on the tendon force while moving (a bare 100 N on the fingers' 5 N s/m
// of damping would slam them shut at 10 m/s, and the supervisor's joint_velocity monitor would say so).
#pragma once

#include "robot/arm/arm_types.h"
#include "robot/model/robot_state.h"

namespace sag::arm {

struct GripperParams {
  double open_force_n = 20;         // tendon force that opens and keeps open [N]
  double grip_force_n = 100;        // closing force [N] (2F-85: 20-235 N)
  double max_force_n = 235;         // never more than this [N]
  double contact_threshold_n = 2;   // a pad touches when it feels this much [N]
  double empty_opening_m = 0.003;   // closed to this opening with no contact: nothing in the hand [m]
  double speed_mps = 0.15;          // finger travel speed, per finger (facts 3: 20-150 mm/s) [m/s]
  double speed_gain = 20.0;         // speed loop, per finger [N s/m] (finger + armature 0.17 kg: 7 ms)
  double finger_damping = 5.0;      // the finger joints' damping (models/hyqreal_gen3.xml), fed forward [N s/m]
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
