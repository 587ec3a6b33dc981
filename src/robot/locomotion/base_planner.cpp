#include "robot/locomotion/base_planner.h"

#include <algorithm>
#include <cmath>

#include "common/math.h"

namespace sag::locomotion {

namespace {
double approach(double current, double target, double max_step) {
  return current + std::clamp(target - current, -max_step, max_step);
}
double clampFlag(double v, double lo, double hi, bool& flag) {
  if (!std::isfinite(v)) {
    flag = true;
    return 0.0;
  }
  if (v < lo || v > hi) flag = true;
  return std::clamp(v, lo, hi);
}
}  // namespace

void BasePlanner::reset(const RobotModel& model, double height) {
  yaw_ = model.heading();
  // Flat ground under the feet: the lowest foot sphere's bottom.
  double z = model.footPosition(0).z() - model.footRadius(0);
  for (int l = 1; l < kNumLegs; ++l) z = std::min(z, model.footPosition(l).z() - model.footRadius(l));
  ground_z_ = z;
  f_ = BaseCommand{};
  f_.height = height;
  ref_.pos = model.basePosition();
  ref_.pos.z() = ground_z_ + height;
  ref_.vel.setZero();
  ref_.angvel.setZero();
  ref_.rot = rotZ(yaw_);
}

const BaseReference& BasePlanner::update(double dt, const BaseCommand& cmd, const RobotModel& model) {
  clamped_ = false;
  const double vx = clampFlag(cmd.vx, -l_.max_vx, l_.max_vx, clamped_);
  const double vy = clampFlag(cmd.vy, -l_.max_vy, l_.max_vy, clamped_);
  const double wz = clampFlag(cmd.yaw_rate, -l_.max_yaw_rate, l_.max_yaw_rate, clamped_);
  const double h = clampFlag(cmd.height, l_.min_height, l_.max_height, clamped_);
  const double pitch = clampFlag(cmd.pitch, -l_.max_pitch, l_.max_pitch, clamped_);
  f_.vx = approach(f_.vx, vx, l_.acc_lin * dt);
  f_.vy = approach(f_.vy, vy, l_.acc_lin * dt);
  f_.yaw_rate = approach(f_.yaw_rate, wz, l_.acc_yaw * dt);
  const double h_prev = f_.height, p_prev = f_.pitch;
  f_.height = approach(f_.height, h, l_.height_rate * dt);
  f_.pitch = approach(f_.pitch, pitch, l_.pitch_rate * dt);

  // Integrate, and keep the reference on a leash around the measured base.
  yaw_ += f_.yaw_rate * dt;
  const double yaw_err = wrapAngle(yaw_ - model.heading());
  if (std::fabs(yaw_err) > l_.yaw_leash_rad) yaw_ = model.heading() + std::copysign(l_.yaw_leash_rad, yaw_err);
  const Eigen::Matrix3d R_yaw = rotZ(yaw_);
  ref_.vel = R_yaw * Eigen::Vector3d(f_.vx, f_.vy, (f_.height - h_prev) / dt);
  ref_.pos += ref_.vel * dt;
  ref_.pos.z() = ground_z_ + f_.height;
  Eigen::Vector2d e = ref_.pos.head<2>() - model.basePosition().head<2>();
  if (e.norm() > l_.position_leash_m) ref_.pos.head<2>() = model.basePosition().head<2>() + e * (l_.position_leash_m / e.norm());
  ref_.rot = R_yaw * Eigen::AngleAxisd(f_.pitch, Eigen::Vector3d::UnitY()).toRotationMatrix();
  ref_.angvel = Eigen::Vector3d(0, 0, f_.yaw_rate) + R_yaw * Eigen::Vector3d(0, (f_.pitch - p_prev) / dt, 0);
  return ref_;
}

}  // namespace sag::locomotion
