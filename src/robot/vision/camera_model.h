// Pinhole camera model of the eye-in-hand RGB-D camera.
// Pixels follow OpenCV: (u, v) centres at integer coordinates, u right, v down. The optical frame is
// z forward, x right, y down (REP-103 optical frames). Colour and depth are aligned (one camera).
#pragma once

#include <cmath>

#include <Eigen/Dense>
#include <mujoco/mujoco.h>

namespace sag::vision {

struct CameraIntrinsics {
  int width = 0, height = 0;
  double fx = 0, fy = 0, cx = 0, cy = 0;  // [px]
  double near_m = 0, far_m = 0;           // clipping planes of the rendered depth [m]

  // Normalised image coordinates (x, y) = ((u - cx)/fx, (v - cy)/fy) of a pixel.
  Eigen::Vector2d normalised(double u, double v) const { return {(u - cx) / fx, (v - cy) / fy}; }
  // Pixel of a point given in the optical frame (z > 0).
  Eigen::Vector2d project(const Eigen::Vector3d& p_optical) const {
    return {cx + fx * p_optical.x() / p_optical.z(), cy + fy * p_optical.y() / p_optical.z()};
  }
  // Point in the optical frame of pixel (u, v) at z-depth Z [m].
  Eigen::Vector3d deproject(double u, double v, double Z) const {
    return {(u - cx) / fx * Z, (v - cy) / fy * Z, Z};
  }
};

// Intrinsics of a MuJoCo camera rendered at width x height. MuJoCo fixes the vertical field of view
// (fovy) and derives the horizontal one from the aspect, so fy = (h/2) / tan(fovy/2) and fx = fy
// (square pixels; deriving fx from the width with fovy would be wrong for non-square images).
inline CameraIntrinsics cameraIntrinsics(const mjModel* m, int cam_id, int width, int height) {
  CameraIntrinsics K;
  K.width = width;
  K.height = height;
  K.fy = 0.5 * height / std::tan(0.5 * m->cam_fovy[cam_id] * M_PI / 180.0);
  K.fx = K.fy;
  K.cx = 0.5 * (width - 1);
  K.cy = 0.5 * (height - 1);
  K.near_m = m->vis.map.znear * m->stat.extent;
  K.far_m = m->vis.map.zfar * m->stat.extent;
  return K;
}

}  // namespace sag::vision
