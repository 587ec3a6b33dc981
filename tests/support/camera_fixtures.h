// Test fixtures of the camera path: the D435i's colour intrinsics at 640x480, a uniform RGB-D frame, and a valid
// detection of a point given in the optical frame (as segmentation would report the bottle there).
#pragma once

#include <cmath>

#include <Eigen/Dense>

#include "sim/renderer.h"
#include "robot/vision/camera_model.h"
#include "robot/vision/detection.h"

namespace sag::test {

// 640x480, 43 deg vertical field of view (facts 4.1), the principal point at the image centre.
inline vision::CameraIntrinsics d435() {
  vision::CameraIntrinsics K;
  K.width = 640;
  K.height = 480;
  K.fx = K.fy = 240.0 / std::tan(21.5 * M_PI / 180.0);
  K.cx = 319.5;
  K.cy = 239.5;
  return K;
}

// A w x h frame of grey pixels at depth z everywhere [m].
inline sim::RgbdFrame flatFrame(float z, int w = 64, int h = 48) {
  sim::RgbdFrame f;
  f.width = w;
  f.height = h;
  f.rgb.assign(static_cast<size_t>(w) * h * 3, 128);
  f.depth_m.assign(static_cast<size_t>(w) * h, z);
  return f;
}

// A valid detection of the point p_optical (optical frame [m]) captured at `stamp`.
inline vision::Detection detectionOf(const Eigen::Vector3d& p_optical, const vision::CameraIntrinsics& K,
                                     double stamp) {
  vision::Detection d;
  d.valid = true;
  d.stamp_s = stamp;
  d.center_px = K.project(p_optical);
  d.depth_m = p_optical.z();
  d.depth_samples = 100;
  d.p_optical = p_optical;
  return d;
}

}  // namespace sag::test
