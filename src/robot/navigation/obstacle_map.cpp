#include "robot/navigation/obstacle_map.h"

#include <algorithm>
#include <cmath>

namespace sag::navigation {

ObstacleMap::ObstacleMap(const ObstacleMapParams& p)
    : p_(p), n_(static_cast<int>(std::ceil(2 * p.half_size_m / p.cell_m))), evidence_(static_cast<size_t>(n_ * n_), 0),
      observed_(evidence_.size(), 0),
      shadow_(evidence_.size(), 0) {}

void ObstacleMap::reset() {
  std::fill(evidence_.begin(), evidence_.end(), 0);
  std::fill(observed_.begin(), observed_.end(), 0);
  std::fill(shadow_.begin(), shadow_.end(), 0);
}

bool ObstacleMap::cellOf(const Eigen::Vector2d& xy, int& ix, int& iy) const {
  if (!xy.allFinite()) return false;
  ix = static_cast<int>(std::floor((xy.x() + p_.half_size_m) / p_.cell_m));
  iy = static_cast<int>(std::floor((xy.y() + p_.half_size_m) / p_.cell_m));
  return ix >= 0 && iy >= 0 && ix < n_ && iy < n_;
}

Eigen::Vector2d ObstacleMap::centre(int ix, int iy) const {
  return Eigen::Vector2d((ix + 0.5) * p_.cell_m - p_.half_size_m, (iy + 0.5) * p_.cell_m - p_.half_size_m);
}

bool ObstacleMap::occupiedAt(const Eigen::Vector2d& xy) const {
  int ix, iy;
  return !cellOf(xy, ix, iy) || occupied(ix, iy);
}

int ObstacleMap::occupiedCount() const {
  int n = 0;
  for (int iy = 0; iy < n_; ++iy) {
    for (int ix = 0; ix < n_; ++ix) n += occupied(ix, iy);
  }
  return n;
}

void ObstacleMap::bump(int ix, int iy, int delta) {
  observed_[static_cast<size_t>(iy * n_ + ix)] = 1;
  std::int8_t& e = evidence_[static_cast<size_t>(iy * n_ + ix)];
  e = static_cast<std::int8_t>(std::clamp(e + delta, 0, p_.max_evidence));
}

void ObstacleMap::addPoint(const Eigen::Vector3d& camera, const Eigen::Vector3d& point) {
  if (!camera.allFinite() || !point.allFinite()) return;
  const Eigen::Vector3d ray = point - camera;
  const double range = ray.norm();
  if (range > p_.max_range_m || range < 1e-6) return;
  const bool obstacle = point.z() > p_.floor_m && point.z() < p_.max_height_m;
  if (point.z() >= p_.max_height_m) return;  // above anything the base hits: no evidence either way
  // The cells the ray passes over, in half-cell steps, low enough to be seen free (not the point's own cell).
  int end_x, end_y;
  const bool end_in = cellOf(point.head<2>(), end_x, end_y);
  const double horizontal = ray.head<2>().norm();
  const int steps = static_cast<int>(std::ceil(horizontal / (0.5 * p_.cell_m)));
  int last_x = -1, last_y = -1;
  for (int k = 0; k < steps; ++k) {
    const double s = static_cast<double>(k) / steps;
    const Eigen::Vector3d q = camera + s * ray;
    int ix, iy;
    if (q.z() > p_.clear_below_m || !cellOf(q.head<2>(), ix, iy)) continue;
    if ((ix == last_x && iy == last_y) || (end_in && ix == end_x && iy == end_y)) continue;
    bump(ix, iy, -p_.miss);
    last_x = ix;
    last_y = iy;
  }
  if (end_in) bump(end_x, end_y, obstacle ? p_.hit : -p_.miss);
  if (obstacle && end_in && occupied(end_x, end_y)) shadow(point, ray);
}

void ObstacleMap::shadow(const Eigen::Vector3d& point, const Eigen::Vector3d& ray) {
  const double horizontal = ray.head<2>().norm();
  if (!(p_.shadow_m > 0) || horizontal < 1e-6) return;
  const Eigen::Vector2d step = ray.head<2>() * (0.5 * p_.cell_m / horizontal);
  const int steps = static_cast<int>(std::ceil(p_.shadow_m / (0.5 * p_.cell_m)));
  for (int k = 1; k <= steps; ++k) {
    int ix, iy;
    if (!cellOf(point.head<2>() + k * step, ix, iy)) return;
    shadow_[static_cast<size_t>(iy * n_ + ix)] = 1;
  }
}

void ObstacleMap::markFree(const SelfBox& box) {
  const double r = box.half_m.norm();
  int x0, y0, x1, y1;
  if (!cellOf(box.pos.head<2>() - Eigen::Vector2d::Constant(r), x0, y0) ||
      !cellOf(box.pos.head<2>() + Eigen::Vector2d::Constant(r), x1, y1)) {
    return;  // at the map's edge: left as it is
  }
  for (int iy = y0; iy <= y1; ++iy) {
    for (int ix = x0; ix <= x1; ++ix) {
      const Eigen::Vector2d c = centre(ix, iy);
      if (!box.contains(Eigen::Vector3d(c.x(), c.y(), box.pos.z()))) continue;
      const size_t i = static_cast<size_t>(iy * n_ + ix);
      observed_[i] = 1;
      evidence_[i] = 0;
    }
  }
}

void ObstacleMap::addDepth(const float* depth_m, int width, int height, const Eigen::Matrix3d& K,
                           const Eigen::Vector3d& cam_pos, const Eigen::Matrix3d& cam_rot, int stride,
                           const SelfBox* self) {
  const double fx = K(0, 0), fy = K(1, 1), cx = K(0, 2), cy = K(1, 2);
  for (int v = stride / 2; v < height; v += stride) {
    for (int u = stride / 2; u < width; u += stride) {
      const double z = depth_m[static_cast<size_t>(v) * static_cast<size_t>(width) + static_cast<size_t>(u)];
      if (!(z > 0) || !std::isfinite(z)) continue;
      const Eigen::Vector3d optical((u - cx) / fx * z, (v - cy) / fy * z, z);
      const Eigen::Vector3d point = cam_pos + cam_rot * optical;
      if (!self || !self->contains(point)) addPoint(cam_pos, point);
    }
  }
}

}  // namespace sag::navigation
