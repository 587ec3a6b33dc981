// ObstacleMap: a 2-D grid of what the base would hit, in the odometry frame, filled from the camera's depth
// (issue 27). A point above the floor and below the trunk's top is evidence of an obstacle in its cell; a ray
// that passes low over a cell (below clear_below_m) on its way to a point is evidence that the cell is free, so
// that seeing the floor behind a moved obstacle clears it. Evidence saturates, so an obstacle seen often is not
// cleared by one ray. Fixed size, allocated at construction; addPoint/addDepth allocate nothing.
#pragma once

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
  int occupied_from = 3;         // a cell with this much evidence is an obstacle
};

class ObstacleMap {
 public:
  explicit ObstacleMap(const ObstacleMapParams& p = {});
  void reset();
  // One observed point and the camera it was seen from, odometry frame [m].
  void addPoint(const Eigen::Vector3d& camera, const Eigen::Vector3d& point);
  // A depth image (metres along the optical axis, row-major; 0 or non-finite: no return), every stride-th pixel
  // back-projected with the intrinsics K from the camera's pose (odometry <- optical).
  void addDepth(const float* depth_m, int width, int height, const Eigen::Matrix3d& K, const Eigen::Vector3d& cam_pos,
                const Eigen::Matrix3d& cam_rot, int stride);
  int cells() const { return n_; }  // per side
  bool cellOf(const Eigen::Vector2d& xy, int& ix, int& iy) const;  // false: outside the map
  Eigen::Vector2d centre(int ix, int iy) const;
  bool occupied(int ix, int iy) const { return evidence_[static_cast<size_t>(iy * n_ + ix)] >= p_.occupied_from; }
  bool occupiedAt(const Eigen::Vector2d& xy) const;  // outside the map: occupied
  int occupiedCount() const;
  const ObstacleMapParams& params() const { return p_; }

 private:
  void bump(int ix, int iy, int delta);
  ObstacleMapParams p_;
  int n_;
  std::vector<std::int8_t> evidence_;
};

}  // namespace sag::navigation
