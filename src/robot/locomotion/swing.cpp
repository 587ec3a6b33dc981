#include "robot/locomotion/swing.h"

#include <algorithm>
#include <cmath>

#include "common/math.h"

namespace sag::locomotion {

namespace {
// Minimum-jerk blend b(s) = 10 s^3 - 15 s^4 + 6 s^5 and its derivative.
double blend(double s) { return s * s * s * (10 - 15 * s + 6 * s * s); }
double blendDot(double s) { return 30 * s * s * (1 - s) * (1 - s); }
}  // namespace

SwingPoint swingPoint(const Eigen::Vector3d& p0, const Eigen::Vector3d& pf, double s, double T,
                      const SwingParams& p) {
  s = std::clamp(s, 0.0, 1.0);
  const double b = blend(s), bd = blendDot(s) / T;
  SwingPoint out;
  out.p = p0 + (pf - p0) * b;
  out.v = (pf - p0) * bd;
  const double bump = 16 * s * s * (1 - s) * (1 - s);
  const double bump_d = 32 * s * (1 - s) * (1 - 2 * s) / T;
  out.p.z() += p.height_m * bump;
  out.v.z() += p.height_m * bump_d;
  return out;
}

SwingPoint lateSearchPoint(const Eigen::Vector3d& target, double t_late, const SwingParams& p) {
  SwingPoint out;
  out.p = target;
  out.p.z() -= p.late_search_speed * t_late;
  out.v = Eigen::Vector3d(0, 0, -p.late_search_speed);
  return out;
}

Eigen::Vector3d foothold(const Eigen::Vector3d& base_pos, double heading, const Eigen::Vector2d& nominal_hf,
                         const Eigen::Vector2d& v_hf, const Eigen::Vector2d& v_des_hf, double yaw_rate_des,
                         double t_td, double T_st, double base_height, double ground_z, const FootholdParams& p) {
  // Heading at mid-stance, and where the base will be at touchdown.
  const double yaw_mid = heading + yaw_rate_des * (t_td + 0.5 * T_st);
  const Eigen::Matrix2d R_now = rotZ(heading).topLeftCorner<2, 2>();
  const Eigen::Matrix2d R_mid = rotZ(yaw_mid).topLeftCorner<2, 2>();
  const double tc = std::sqrt(std::max(base_height, 0.1) / 9.81);
  Eigen::Vector2d offset = v_des_hf * (0.5 * T_st) + p.capture_gain * tc * (v_hf - v_des_hf);
  if (offset.norm() > p.max_step_m) offset *= p.max_step_m / offset.norm();
  const Eigen::Vector2d base_td = base_pos.head<2>() + R_now * v_hf * t_td;
  const Eigen::Vector2d f = base_td + R_mid * nominal_hf + R_now * offset;
  return {f.x(), f.y(), ground_z};
}

}  // namespace sag::locomotion
