#include "robot/estimation/state_estimator.h"

namespace sag::estimation {

StateEstimator::StateEstimator(const EstimationParams& p)
    : p_(p), ekf_(p.source == EstimationParams::Source::Ekf), contacts_(p.contact), base_(p.base) {}

void StateEstimator::align(const RobotModel& model, const ImuReading& imu, RobotState& st) {
  std::array<Eigen::Vector3d, kNumLegs> feet;
  const Eigen::Matrix3d& R = model.baseRotation();
  for (int l = 0; l < kNumLegs; ++l) feet[l] = R.transpose() * (model.footPosition(l) - model.basePosition());
  const BasePose pose = poseOnFeet(feet, model.footRadius(0), p_.start);
  const Eigen::Vector3d w = imu.angular_rate_radps.allFinite() ? imu.angular_rate_radps : Eigen::Vector3d::Zero();
  // At rest: the legs' velocity is no measure while the robot is set down (its feet move in the air).
  base_.reset(pose.pos, pose.quat, Eigen::Vector3d::Zero(), w);
  writeBase(st);
}

void StateEstimator::predict(const ImuReading& imu, double dt, RobotState& st) {
  if (!odometry_) return;  // standing down: the alignment holds
  base_.predict(imu, dt);
  writeBase(st);
}

void StateEstimator::correct(const RobotSensors& s, const RobotModel& model, double dt, const ContactPrior& prior,
                             RobotState& st) {
  // No foot sensor: contact from the torques the legs applied and the gait's schedule (contact_estimator.h).
  contacts_.update(model, st.qd, s.tau_measured, dt, prior);
  for (int l = 0; l < kNumLegs; ++l) {
    st.foot_contact[l] = contacts_.contact(l);
    st.foot_force_n[l] = contacts_.force(l).norm();
  }
  if (!odometry_) {
    odometry_ = settled(model, st);
    align(model, s.imu, st);
    return;
  }
  // The legs' odometry corrects the prediction (the model keeps the predicted base for this tick: the correction
  // of one tick is far below what the controllers resolve).
  base_.update(model, st.qd, contacts_);
  writeBase(st);
}

// The odometry starts once the robot has stood still on its four feet for kStillTicks; at the latest after
// kStandTicks on four feet, or when a foot lifts after kStillTicks on four (the gait started: the alignment no
// longer holds).
bool StateEstimator::settled(const RobotModel& model, const RobotState& st) {
  bool four = true;
  for (int l = 0; l < kNumLegs; ++l) four = four && st.foot_contact[l];
  if (!four) return stand_ticks_ >= kStillTicks;
  ++stand_ticks_;
  still_ticks_ = standingStill(model, st) ? still_ticks_ + 1 : 0;
  return still_ticks_ >= kStillTicks || stand_ticks_ >= kStandTicks;
}

// Standing on four feet: each foot in contact and still relative to the trunk. A robot being dropped or set down
// is not: its feet move in the air.
bool StateEstimator::standingStill(const RobotModel& model, const RobotState& st) const {
  constexpr double kFootSpeed = 0.03;  // [m/s]: the encoders' noise through the legs is ~0.01
  for (int l = 0; l < kNumLegs; ++l) {
    if (!st.foot_contact[l]) return false;
    const auto qd_l = st.qd.segment<3>(kLegJoint + 3 * l);
    const Eigen::Vector3d v = model.footJacobian(l).middleCols<3>(kLegDof + 3 * l) * qd_l;
    if (!(v.norm() < kFootSpeed)) return false;
  }
  return true;
}

void StateEstimator::writeBase(RobotState& st) const {
  if (!ekf_) return;
  const BaseEstimate& e = base_.estimate();
  st.base_pos = e.pos;
  st.base_quat = e.quat;
  st.base_linvel_world = e.linvel_world;
  st.base_angvel_body = e.angvel_body;
}

}  // namespace sag::estimation
