#include "robot/behavior/grasp_clearance.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace sag::behavior {

namespace {

// Distance from point q to the rectangle centred at c with unit axes x, y and half-sizes hx, hy (2-D) [m].
double rectDistance(const Eigen::Vector2d& q, const Eigen::Vector2d& c, const Eigen::Vector2d& x, double hx,
                    double hy) {
  const Eigen::Vector2d d = q - c;
  const Eigen::Vector2d y(-x.y(), x.x());
  const double ex = std::max(0.0, std::abs(d.dot(x)) - hx), ey = std::max(0.0, std::abs(d.dot(y)) - hy);
  return std::hypot(ex, ey);
}

}  // namespace

double fingerClearance(const FingerVolume& f, const Eigen::Vector3d& tcp_hf, double yaw,
                       const vision::NearbyObject* objects, int n) {
  const Eigen::Vector2d x(-std::sin(yaw), std::cos(yaw));  // the finger axis (toolRotation's x)
  const double mid = 0.5 * (f.finger_inner_m + f.finger_outer_m), hx = 0.5 * (f.finger_outer_m - f.finger_inner_m);
  const double tips_z = tcp_hf.z() - f.finger_below_tcp_m;
  double best = std::numeric_limits<double>::infinity();
  for (int i = 0; i < n; ++i) {
    const vision::NearbyObject& o = objects[i];
    if (!(o.top_m > tips_z)) continue;  // below the fingertips: the fingers pass over it
    for (double side : {-1.0, 1.0}) {
      const Eigen::Vector2d c = tcp_hf.head<2>() + side * mid * x;
      best = std::min(best, rectDistance(o.centre.head<2>(), c, x, hx, f.finger_half_width_m) - o.radius_m);
    }
  }
  return best;
}

double clearGraspYaw(const FingerVolume& f, const Eigen::Vector3d& tcp_hf, double approach_yaw,
                     const vision::NearbyObject* objects, int n, double& clearance) {
  clearance = fingerClearance(f, tcp_hf, approach_yaw, objects, n);
  if (clearance >= f.margin_m) return approach_yaw;
  double yaw = approach_yaw;
  constexpr double kStep = 15.0 * M_PI / 180.0;
  for (int k = 1; k <= 6; ++k) {  // +-15 .. +-90 deg: the fingers are symmetric, so these cover every yaw
    for (double s : {1.0, -1.0}) {
      const double y = approach_yaw + s * k * kStep;
      const double c = fingerClearance(f, tcp_hf, y, objects, n);
      if (c > clearance + 1e-9) clearance = c, yaw = y;
    }
  }
  return yaw;
}

}  // namespace sag::behavior
