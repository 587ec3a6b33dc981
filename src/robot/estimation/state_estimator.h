// The robot's state estimation in its tick's order, for Robot::tick (and bench_estimator, which times it):
//   align (the first tick: the pose the legs stand the robot at, start_alignment.h)
//   predict (the IMU, once the robot has stood planted on its four feet: settled()) => RobotModel::update =>
//   correct (the feet's contacts from the joint torques and the gait's prior of the last tick; the legs' odometry
//   update, or, not yet settled, the
//   alignment again: a robot is set down, the simulator drops it a few millimetres at t = 0).
// With estimation.source = truth the estimate runs in the shadow (the state's base is the caller's).
#pragma once

#include "robot/estimation/estimation.h"
#include "robot/io.h"
#include "robot/model/robot_model.h"
#include "robot/model/robot_state.h"

namespace sag::estimation {

class StateEstimator {
 public:
  static constexpr int kStillTicks = 50, kStandTicks = 500;
  explicit StateEstimator(const EstimationParams& p);
  bool started() const { return base_.initialised(); }
  // From the model updated with this tick's joints (the feet in the trunk frame do not depend on the base's pose).
  void align(const RobotModel& model, const ImuReading& imu, RobotState& st);
  void predict(const ImuReading& imu, double dt, RobotState& st);
  void correct(const RobotSensors& s, const RobotModel& model, double dt, const ContactPrior& prior, RobotState& st);
  const ContactEstimator& contacts() const { return contacts_; }
  const BaseEstimator& base() const { return base_; }

 private:
  bool settled(const RobotModel& model, const RobotState& st, const ImuReading& imu);
  bool planted(const RobotModel& model, const RobotState& st, const ImuReading& imu, Eigen::Vector3d* v_base) const;
  void writeBase(RobotState& st) const;
  EstimationParams p_;
  bool ekf_;
  ContactEstimator contacts_;
  BaseEstimator base_;
  bool odometry_ = false;  // the IMU and the legs move the estimate (false: the alignment, at the start)
  int stand_ticks_ = 0, planted_ticks_ = 0;  // ticks on four feet, and of those planted in a row
};

}  // namespace sag::estimation
