#include "robot/estimation/state_estimator.h"

#include <cmath>

namespace sag::estimation {

StateEstimator::StateEstimator(const EstimationParams& p)
    : p_(p), ekf_(p.source == EstimationParams::Source::Ekf), contacts_(p.contact), base_(p.base) {}

void StateEstimator::align(const RobotModel& model, const ImuReading& imu, RobotState& st) {
  std::array<Eigen::Vector3d, kNumLegs> feet;
  const Eigen::Matrix3d& R = model.baseRotation();
  for (int l = 0; l < kNumLegs; ++l) feet[l] = R.transpose() * (model.footPosition(l) - model.basePosition());
  const BasePose pose = poseOnFeet(feet, model.footRadius(0), p_.start);
  const Eigen::Vector3d w = imu.angular_rate_radps.allFinite() ? imu.angular_rate_radps : Eigen::Vector3d::Zero();
  // At rest while the robot is set down (its feet move in the air, then sink into the floor at the landing); the
  // legs' velocity once it has stood planted (the odometry's first tick).
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
  if (planted_ticks_ >= kStillTicks) planted(model, st, imu, &v);
  base_.reset(pose.pos, pose.quat, v, w);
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
    odometry_ = settled(model, st, s.imu);
    align(model, s.imu, st);
    return;
  }
  // The legs' odometry corrects the prediction (the model keeps the predicted base for this tick: the correction
  // of one tick is far below what the controllers resolve).
  base_.update(model, st.qd, contacts_);
  writeBase(st);
}

// The odometry starts once the robot has stood planted on its four feet for kStillTicks; at the latest after
// kStandTicks on four feet, or when a foot lifts after kStillTicks on four (the gait started: the alignment no
// longer holds).
bool StateEstimator::settled(const RobotModel& model, const RobotState& st, const ImuReading& imu) {
  bool four = true;
  for (int l = 0; l < kNumLegs; ++l) four = four && st.foot_contact[l];
  if (!four) return stand_ticks_ >= kStillTicks;
  ++stand_ticks_;
  planted_ticks_ = planted(model, st, imu, nullptr) ? planted_ticks_ + 1 : 0;
  return planted_ticks_ >= kStillTicks || stand_ticks_ >= kStandTicks;
}

// Planted on four feet: each in contact, their velocities relative to the trunk within kFootSpread of their mean
// (the trunk moves as one body over feet that stay put; a leg in the air or a foot sliding breaks it), and the
// accelerometer reading the floor's support (within kSupport of g: not falling, not in the landing's impact).
// v_base: the trunk's velocity over the planted feet, world [m/s].
bool StateEstimator::planted(const RobotModel& model, const RobotState& st, const ImuReading& imu,
                             Eigen::Vector3d* v_base) const {
  constexpr double kFootSpread = 0.03;  // [m/s]: the encoders' noise through the legs is ~0.01
  constexpr double kSupport = 1.0;      // [m/s^2]
  const double f = imu.specific_force_mps2.norm();
  if (!(std::fabs(f - 9.81) < kSupport)) return false;
  const Eigen::Vector3d w_world = model.baseRotation() * st.base_angvel_body;
  std::array<Eigen::Vector3d, kNumLegs> v;  // each foot's: the trunk's velocity if that foot stays put
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (int l = 0; l < kNumLegs; ++l) {
    if (!st.foot_contact[l]) return false;
    const auto qd_l = st.qd.segment<3>(kLegJoint + 3 * l);
    const Eigen::Vector3d r = model.footPosition(l) - model.basePosition();
    v[l] = -(model.footJacobian(l).middleCols<3>(kLegDof + 3 * l) * qd_l) - w_world.cross(r);
    mean += v[l] / kNumLegs;
  }
  for (const auto& vl : v) {
    if (!((vl - mean).norm() < kFootSpread)) return false;
  }
  if (v_base) *v_base = mean;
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
