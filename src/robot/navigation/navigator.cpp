#include "robot/navigation/navigator.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace sag::navigation {

Navigator::Navigator(const NavigationParams& p) : p_(p), map_(p.map), planner_(map_, p.planner), vantages_(map_) {}

void Navigator::onDepth(const float* depth_m, int width, int height, const Eigen::Matrix3d& K,
                        const Eigen::Vector3d& cam_pos, const Eigen::Matrix3d& cam_rot, const Eigen::Vector3d& base_pos,
                        const Eigen::Matrix3d& base_rot) {
  if (!p_.enabled || !depth_m || frames_++ % p_.frame_every != 0) return;
  const SelfBox self{base_pos, base_rot, p_.self_half_m};
  map_.markFree(self);  // the robot stands there: nothing else does
  map_.addDepth(depth_m, width, height, K, cam_pos, cam_rot, p_.pixel_stride, &self);
}

PlanStatus Navigator::plan(double t, const Eigen::Vector2d& start, const Eigen::Vector2d& goal, double tolerance_m,
                           bool now) {
  const bool due =
      now || t - planned_at_ >= p_.replan_period_s || (goal - planned_goal_).norm() > p_.replan_goal_moved_m;
  if (!due) return status_;
  planned_at_ = t;
  planned_goal_ = goal;
  ++plans_;
  status_ = planner_.plan(map_, start, goal, path_, tolerance_m);
  return status_;
}

bool Navigator::blocksView(const Eigen::Vector2d& a, const Eigen::Vector2d& b) const {
  const int steps = static_cast<int>(std::ceil((b - a).norm() / (0.5 * map_.params().cell_m)));
  for (int k = 1; k <= steps; ++k) {
    int ix, iy;
    if (map_.cellOf(a + (b - a) * (static_cast<double>(k) / steps), ix, iy) && map_.occupied(ix, iy)) return true;
  }
  return false;
}

Eigen::Vector2d lookAhead(const Path& path, const Eigen::Vector2d& from, double lookahead_m) {
  if (path.count == 0) return from;
  if (path.count == 1) return path.points[0];
  // The nearest point of the path: segment i, fraction s.
  int best = 0;
  double best_s = 0, best_d = std::numeric_limits<double>::infinity();
  for (int i = 0; i + 1 < path.count; ++i) {
    const Eigen::Vector2d a = path.points[i], ab = path.points[i + 1] - a;
    const double len2 = ab.squaredNorm();
    const double s = len2 > 0 ? std::clamp((from - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
    const double d = (a + s * ab - from).norm();
    if (d < best_d) best = i, best_s = s, best_d = d;
  }
  // On from there by lookahead_m.
  double left = lookahead_m;
  Eigen::Vector2d p = path.points[best] + best_s * (path.points[best + 1] - path.points[best]);
  for (int i = best; i + 1 < path.count; ++i) {
    const Eigen::Vector2d q = path.points[i + 1];
    const double seg = (q - p).norm();
    if (seg >= left) return p + (q - p) * (left / seg);
    left -= seg;
    p = q;
  }
  return path.points[path.count - 1];
}

}  // namespace sag::navigation
