// ObstacleMap: a 2-D grid of what the base would hit, in the odometry frame, filled from the camera's depth
// (issue 27). A point above the floor and below the trunk's top is evidence of an obstacle in its cell; a ray
// that passes low over a cell (below clear_below_m) on its way to a point is evidence that the cell is free, so
// that seeing the floor behind a moved obstacle clears it. Evidence saturates, so an obstacle seen often is not
// cleared by one ray. The unseen cells just behind an obstacle's face count as obstacle until seen (shadow_m).
// Fixed size, allocated at construction; addPoint/addDepth allocate nothing.
#pragma once

#include <cmath>
#include <cstdint>
#include <vector>

#include <Eigen/Dense>

namespace sag::navigation {

struct ObstacleMapParams {
  double cell_m = 0.05;          // [m]
  double half_size_m = 6.0;      // the map spans [-h, h] x [-h, h] about the odometry origin [m]
  double floor_m = 0.05;         // a point above this is an obstacle; at or below, the floor [m]
  double max_height_m = 1.0;     // ... up to this (above: nothing the trunk or the legs hit) [m]
  double clear_below_m = 0.25;   // a ray lower than this over a cell sees it free [m]
  double max_range_m = 4.0;      // points farther from the camera are not used [m]
  int hit = 3, miss = 1, max_evidence = 12;  // evidence per hit, per miss; its bound
  int occupied_from = 6;         // a cell with this much evidence is an obstacle: two hits (one is the depth's noise
                                 // as often as not, a floor point 4 m away read 5 cm high)
  // Behind an obstacle's cell, along the ray, cells never observed are taken as obstacle for this far: a face seen
  // is the front of a body whose back is not (until a ray sees the floor there) [m].
  double shadow_m = 0.4;
};

// The robot's own body as its camera sees it (the legs, the trunk): points whose horizontal position lies in this
// box about the trunk are not evidence of anything (a self filter).
struct SelfBox {
  Eigen::Vector3d pos = Eigen::Vector3d::Zero();       // the trunk's origin, odometry frame [m]
  Eigen::Matrix3d rot = Eigen::Matrix3d::Identity();   // odometry <- trunk
  Eigen::Vector2d half_m = Eigen::Vector2d::Zero();    // half-extents along the trunk's x and y [m]
  bool contains(const Eigen::Vector3d& p) const {
    const Eigen::Vector3d b = rot.transpose() * (p - pos);
    return std::fabs(b.x()) <= half_m.x() && std::fabs(b.y()) <= half_m.y();
  }
};

class ObstacleMap {
 public:
  explicit ObstacleMap(const ObstacleMapParams& p = {});
  void reset();
  // One observed point and the camera it was seen from, odometry frame [m].
  void addPoint(const Eigen::Vector3d& camera, const Eigen::Vector3d& point);
  // A depth image (metres along the optical axis, row-major; 0 or non-finite: no return), every stride-th pixel
  // back-projected with the intrinsics K from the camera's pose (odometry <- optical); points in `self` skipped.
  void addDepth(const float* depth_m, int width, int height, const Eigen::Matrix3d& K, const Eigen::Vector3d& cam_pos,
                const Eigen::Matrix3d& cam_rot, int stride, const SelfBox* self = nullptr);
  // The cells under the box (the robot's own footprint) seen free.
  void markFree(const SelfBox& box);
  int cells() const { return n_; }  // per side
  bool cellOf(const Eigen::Vector2d& xy, int& ix, int& iy) const;  // false: outside the map
  Eigen::Vector2d centre(int ix, int iy) const;
  bool occupied(int ix, int iy) const {
    const size_t i = static_cast<size_t>(iy * n_ + ix);
    return evidence_[i] >= p_.occupied_from || (shadow_[i] && !observed_[i]);
  }
  bool occupiedAt(const Eigen::Vector2d& xy) const;  // outside the map: occupied
  // Some ray or point has said something of the cell (seen free or seen occupied); the rest is unknown.
  bool observed(int ix, int iy) const { return observed_[static_cast<size_t>(iy * n_ + ix)] != 0; }
  int occupiedCount() const;
  const ObstacleMapParams& params() const { return p_; }

 private:
  void bump(int ix, int iy, int delta);
  void shadow(const Eigen::Vector3d& point, const Eigen::Vector3d& ray);
  ObstacleMapParams p_;
  int n_;
  std::vector<std::int8_t> evidence_;
  std::vector<std::uint8_t> observed_, shadow_;
};

}  // namespace sag::navigation
