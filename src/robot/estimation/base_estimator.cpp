#include "robot/estimation/base_estimator.h"

#include <cmath>

namespace sag::estimation {

namespace {
constexpr int kP = 0, kV = 3, kTheta = 6, kBg = 9, kBa = 12;  // error-state blocks
const Eigen::Vector3d kGravity(0, 0, -9.81);

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d S;
  S << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return S;
}

// The rotation exp([phi]x) as a quaternion.
Eigen::Quaterniond expQuat(const Eigen::Vector3d& phi) {
  const double angle = phi.norm();
  if (angle < 1e-12) return Eigen::Quaterniond(1, 0.5 * phi.x(), 0.5 * phi.y(), 0.5 * phi.z()).normalized();
  return Eigen::Quaterniond(Eigen::AngleAxisd(angle, phi / angle));
}
}  // namespace

BaseEstimator::BaseEstimator(const BaseEstimatorParams& p) : p_(p) {}

void BaseEstimator::reset(const Eigen::Vector3d& pos, const Eigen::Quaterniond& quat, const Eigen::Vector3d& linvel,
                          const Eigen::Vector3d& angvel_body) {
  x_ = BaseEstimate{};
  x_.pos = pos;
  x_.quat = quat.normalized();
  x_.linvel_world = linvel;
  x_.angvel_body = gyro_ = angvel_body;
  P_.setZero();
  anchored_.fill(false);
  stance_ticks_.fill(0);
  ground_known_ = false;
  // The start is the odometry frame's origin: no position uncertainty.
  P_.block<3, 3>(kV, kV).diagonal().setConstant(p_.init_velocity_sigma * p_.init_velocity_sigma);
  P_.block<3, 3>(kTheta, kTheta).diagonal().setConstant(p_.init_attitude_sigma_rad * p_.init_attitude_sigma_rad);
  P_.block<3, 3>(kBg, kBg).diagonal().setConstant(p_.init_gyro_bias_sigma * p_.init_gyro_bias_sigma);
  P_.block<3, 3>(kBa, kBa).diagonal().setConstant(p_.init_accel_bias_sigma * p_.init_accel_bias_sigma);
  initialised_ = true;
}

void BaseEstimator::predict(const ImuReading& imu, double dt) {
  if (!initialised_ || !(dt > 0)) return;
  const Eigen::Matrix3d R = x_.quat.toRotationMatrix();
  const bool valid = imu.specific_force_mps2.allFinite() && imu.angular_rate_radps.allFinite();
  // A lost IMU sample: coast on the last rate and at constant velocity (the covariance still grows).
  if (valid) gyro_ = imu.angular_rate_radps;
  const Eigen::Vector3d w = gyro_ - x_.gyro_bias;
  const Eigen::Vector3d f = valid ? Eigen::Vector3d(imu.specific_force_mps2 - x_.accel_bias) : -R.transpose() * kGravity;
  const Eigen::Vector3d a = R * f + kGravity;
  x_.pos += x_.linvel_world * dt + 0.5 * a * dt * dt;
  x_.linvel_world += a * dt;
  x_.quat = (x_.quat * expQuat(w * dt)).normalized();
  x_.angvel_body = w;

  Matrix15 F = Matrix15::Identity();
  F.block<3, 3>(kP, kV) = Eigen::Matrix3d::Identity() * dt;
  F.block<3, 3>(kV, kTheta) = -skew(R * f) * dt;
  F.block<3, 3>(kV, kBa) = -R * dt;
  F.block<3, 3>(kTheta, kBg) = -R * dt;
  P_ = F * P_ * F.transpose();
  // White noise on the rates (isotropic, so rotating it to the world changes nothing) and the bias walks.
  P_.block<3, 3>(kV, kV).diagonal().array() += p_.accel_noise * p_.accel_noise * dt;
  // The legs' velocities err together over a stance (not white): a position walk keeps the position's variance
  // from collapsing under them, so the feet's height anchors keep their weight.
  P_.block<3, 3>(kP, kP).diagonal().array() += p_.position_walk * p_.position_walk * dt;
  P_.block<3, 3>(kTheta, kTheta).diagonal().array() += p_.gyro_noise * p_.gyro_noise * dt;
  P_.block<3, 3>(kBg, kBg).diagonal().array() += p_.gyro_bias_walk * p_.gyro_bias_walk * dt;
  P_.block<3, 3>(kBa, kBa).diagonal().array() += p_.accel_bias_walk * p_.accel_bias_walk * dt;
}

void BaseEstimator::update(const RobotModel& model, const JointVector& qd, const ContactEstimator& feet) {
  x_.feet_used = x_.feet_slipping = 0;
  if (!initialised_ || !qd.allFinite()) return;
  const Eigen::Vector3d w_world = x_.quat.toRotationMatrix() * x_.angvel_body;
  const Eigen::Matrix3d Rm = Eigen::Matrix3d::Identity() * p_.leg_velocity_sigma * p_.leg_velocity_sigma;
  const Eigen::Matrix3d Rgate = Eigen::Matrix3d::Identity() * p_.slip_sigma * p_.slip_sigma;
  for (int l = 0; l < kNumLegs; ++l) {
    if (!feet.contact(l)) continue;
    // A foot lands moving and slides a few millimetres while its load builds up: not yet a still contact.
    if (stance_ticks_[l] < p_.velocity_delay_ticks) {
      ++stance_ticks_[l];
      continue;
    }
    const auto qd_l = qd.segment<3>(kLegJoint + 3 * l);
    const Eigen::Vector3d r = model.footPosition(l) - model.basePosition();
    const Eigen::Vector3d v_rel = model.footJacobian(l).middleCols<3>(kLegDof + 3 * l) * qd_l;
    // The foot is a sphere that rolls: its contact point is still, its centre moves at w_foot x (radius z).
    const Eigen::Vector3d w_foot = w_world + model.footRotationJacobian(l).middleCols<3>(kLegDof + 3 * l) * qd_l;
    const Eigen::Vector3d v_roll = w_foot.cross(Eigen::Vector3d(0, 0, model.footRadius(l)));
    const Eigen::Vector3d z = v_roll - w_world.cross(r) - v_rel;  // the base velocity this stance foot implies
    const Eigen::Vector3d y = z - x_.linvel_world;
    // The gate tests against one tick's noise (slip_sigma), not against the update's weight of a correlated
    // measurement (leg_velocity_sigma): a foot sliding at a few cm/s is caught either way.
    const Eigen::Matrix3d S = P_.block<3, 3>(kV, kV) + Rgate;
    const Eigen::LLT<Eigen::Matrix3d> llt(S);
    if (llt.info() != Eigen::Success || !y.allFinite()) continue;
    if (y.dot(llt.solve(y)) > p_.slip_gate) {  // a slipping foot (or a false contact): not this tick
      ++x_.feet_slipping;
      anchored_[l] = false;  // it lands somewhere else
      stance_ticks_[l] = 0;
      continue;
    }
    Eigen::Matrix<double, 3, 15> H = Eigen::Matrix<double, 3, 15>::Zero();
    H.middleCols<3>(kV).setIdentity();
    apply<3>(H, y, Rm, /*tilt=*/true);
    ++x_.feet_used;
    // The touchdown's impact reads as a load spike (the contact estimator's inertial term): the anchor waits.
    if (++stance_ticks_[l] > p_.anchor_delay_ticks) holdHeight(l, r.z());
  }
  for (int l = 0; l < kNumLegs; ++l) {
    anchored_[l] = anchored_[l] && feet.contact(l);
    if (!feet.contact(l)) stance_ticks_[l] = 0;
  }
  x_.angvel_body = gyro_ - x_.gyro_bias;
}

// A stance foot does not move: from its touchdown its centre's height is an anchor, and the base's height above
// it is what the leg's kinematics measure (Bloesch et al. 2012 keep the feet's positions in the state; this
// keeps only their heights, as fixed anchors). Velocity updates alone integrate any bias of the legs' vertical
// velocity into the height; anchored, the height drifts only by the kinematics' error from one stance to the next.
// The anchor is the height of the foot's centre (a rolling sphere's centre stays at its radius above the ground);
// rel_z: the centre below the base. (The foot's sinking with its load, 1.8-4.3 mm in MuJoCo's soft contact, is not
// modelled: a linear model of it in the rolling radius made the walk's odometry worse, 0.5% -> 1.2%.)
void BaseEstimator::holdHeight(int leg, double rel_z) {
  const double foot_z = x_.pos.z() + rel_z;
  if (!anchored_[leg]) {
    anchored_[leg] = true;
    // On a flat floor every foot stands at the floor's height, the first stance's; otherwise (flat_ground off,
    // uneven ground) at the height it touched down at: then the height ratchets by the kinematics' and the sinking
    // model's errors at each step (about 1 mm/s on trot-in-place).
    if (!p_.flat_ground || !ground_known_) {
      anchor_z_[leg] = foot_z;
      ground_z_ = foot_z;
      ground_known_ = true;
      return;
    }
    anchor_z_[leg] = ground_z_;
  }
  // Only the height: a difference between the feet's heights is the ground's shape as much as the trunk's
  // attitude (which the IMU and the velocities observe), so the anchors neither measure nor correct it.
  Eigen::Matrix<double, 1, 15> H = Eigen::Matrix<double, 1, 15>::Zero();
  H(0, kP + 2) = 1;
  const Eigen::Matrix<double, 1, 1> y(anchor_z_[leg] - foot_z);
  const Eigen::Matrix<double, 1, 1> Rm(p_.foot_height_sigma * p_.foot_height_sigma);
  apply<1>(H, y, Rm, /*tilt=*/false);
}

// One measurement update: K = P H^T S^-1, Joseph form (right for the gain with zeroed rows below). The
// world yaw is not observable from the legs (a rotation about gravity changes no velocity or height they
// measure): its gain is zeroed, so the yaw moves with the gyro alone and is not pulled by the legs' errors; tilt
// false: roll and pitch are left alone too.
template <int M>
void BaseEstimator::apply(const Eigen::Matrix<double, M, 15>& H, const Eigen::Matrix<double, M, 1>& y,
                          const Eigen::Matrix<double, M, M>& Rm, bool tilt) {
  const Eigen::Matrix<double, 15, M> PHt = P_ * H.transpose();
  const Eigen::Matrix<double, M, M> S = H * PHt + Rm;
  Eigen::Matrix<double, 15, M> K = S.ldlt().solve(PHt.transpose()).transpose();
  if (tilt) K.row(kTheta + 2).setZero();
  else K.template middleRows<3>(kTheta).setZero();
  correct(K * y);
  // (I - K H) P (I - K H)^T + K R K^T expanded into rank-M terms: the same for any K, at 15 x M x 15 per product.
  const Eigen::Matrix<double, 15, M> KS = K * S;
  P_ += KS * K.transpose() - K * PHt.transpose() - PHt * K.transpose();
  // The expanded form is symmetric only up to rounding, which a million updates add up into a covariance that is
  // no longer positive definite (measured: the gains blew up after 56 s of trotting): keep it symmetric.
  P_ = (0.5 * (P_ + P_.transpose())).eval();
}

void BaseEstimator::correct(const Vector15& dx) {
  x_.pos += dx.segment<3>(kP);
  x_.linvel_world += dx.segment<3>(kV);
  x_.quat = (expQuat(dx.segment<3>(kTheta)) * x_.quat).normalized();
  x_.gyro_bias += dx.segment<3>(kBg);
  x_.accel_bias += dx.segment<3>(kBa);
}

}  // namespace sag::estimation
