// BasePlanner: base commands (forward/lateral velocity and heading rate in the horizontal frame, base height
// and pitch) rate-limited and integrated into the desired base motion the trunk controller tracks.
// Out-of-range commands are clamped and flagged (the supervisor records it).
#pragma once

#include <Eigen/Dense>

#include "robot/locomotion/trunk_controller.h"
#include "robot/model/robot_model.h"

namespace sag::locomotion {

struct BaseCommand {
  double vx = 0, vy = 0;  // horizontal frame [m/s]
  double yaw_rate = 0;    // [rad/s]
  double height = 0.49;   // trunk origin above the ground [m]
  double pitch = 0;       // [rad], positive leans the nose down (REP-103: +pitch about y)
};

struct BaseLimits {
  double max_vx = 0.6, max_vy = 0.3, max_yaw_rate = 0.8;     // [m/s], [rad/s]
  double min_height = 0.38, max_height = 0.56;               // [m]
  double max_pitch = 0.35;                                   // [rad]
  double acc_lin = 0.5, acc_yaw = 1.0;                       // [m/s^2], [rad/s^2]
  double height_rate = 0.1, pitch_rate = 0.3;                // [m/s], [rad/s]
  double position_leash_m = 0.10, yaw_leash_rad = 0.3;       // max distance of the reference from the base
};

class BasePlanner {
 public:
  explicit BasePlanner(const BaseLimits& l) : l_(l) {}
  // Starts the reference at the current base pose (heading kept, roll/pitch 0) and the given height.
  void reset(const RobotModel& model, double height);
  // (dt, base command, model) => (rate-limited desired base motion). Allocation-free.
  const BaseReference& update(double dt, const BaseCommand& cmd, const RobotModel& model);
  const BaseCommand& filtered() const { return f_; }
  bool lastCommandClamped() const { return clamped_; }
  double desiredHeading() const { return yaw_; }
  double groundHeight() const { return ground_z_; }
  const BaseLimits& limits() const { return l_; }

 private:
  BaseLimits l_;
  BaseCommand f_;
  BaseReference ref_;
  double yaw_ = 0, ground_z_ = 0;
  bool clamped_ = false;
};

}  // namespace sag::locomotion
