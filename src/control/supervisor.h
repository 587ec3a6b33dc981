// Supervisor (robot level: legs, arm and gripper): detects a fall (trunk roll/pitch beyond a bound, trunk too low), a non-finite state or command,
// and an impossible base command; on a fall it stops the gait for good and puts every joint in a damping
// mode (tau = -D qd), and it records why.
#pragma once

#include <string_view>

#include "model/robot_model.h"

namespace sag::control {

struct SupervisorParams {
  double max_tilt_rad = 0.7;        // |roll| or |pitch| beyond this is a fall [rad]
  double min_height_m = 0.25;       // trunk origin above the ground [m]
  double leg_damping = 30.0;        // damping mode [N m s/rad]
  double arm_damping = 3.0;
};

enum class SafetyReason { None, Tilt, Height, NonFiniteState, NonFiniteCommand };
std::string_view toString(SafetyReason r);

class Supervisor {
 public:
  explicit Supervisor(const SupervisorParams& p) : p_(p) {}
  // Returns true when the robot is (now or already) in damping mode.
  bool check(const RobotState& s, const RobotModel& model, double ground_z);
  bool checkCommand(const ActuatorVector& tau);
  void damping(const RobotState& s, ActuatorVector& tau) const;
  bool tripped() const { return reason_ != SafetyReason::None; }
  SafetyReason reason() const { return reason_; }
  double tripTime() const { return trip_time_; }

 private:
  SupervisorParams p_;
  SafetyReason reason_ = SafetyReason::None;
  double trip_time_ = -1;
};

}  // namespace sag::control
