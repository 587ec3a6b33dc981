// The visual features of the Approach phase and their interaction matrices (paper, Sec. III-B).
//
// One feature, one function (ViSP style), each checked on its own against a numerical derivative in
// tests/test_ibvs.cpp. Every matrix maps the camera twist xi_c = (v, w), expressed in the camera OPTICAL frame
// (z forward, x right, y down) with v the velocity of the camera origin, to the rate of the feature for a static
// scene: s_dot = L xi_c (the convention of Chaumette & Hutchinson and of ViSP's vpFeature*::interaction()).
//
// Frames: R_cb is the rotation of the camera optical frame expressed in the base (trunk) frame, R_cb = R_b^T R_c
// (world <- trunk transposed times world <- optical): its columns are the camera axes in base coordinates, so
// (R_cb)_zx = z_b . x_c, the component of the camera x axis along the base z axis (0: no camera roll w.r.t. the
// base). See docs/ibvs.md.
#pragma once

#include <Eigen/Dense>

#include "robot/vision/camera_model.h"
#include "robot/vision/detection.h"

namespace sag::vision {

// Interaction matrix of an image point (paper, Sec. III-B, the 2x6 L_s of a point): normalised coordinates
// (x, y) = ((u - cx)/fx, (v - cy)/fy) and Z the z-depth of the point in the optical frame [m] (the paper says
// "3D distance"; the formula needs the z-depth, which is what the RGB-D camera measures).
//   [ -1/Z   0    x/Z   x y     -(1 + x^2)   y ]
//   [  0    -1/Z  y/Z   1 + y^2  -x y       -x ]
Eigen::Matrix<double, 2, 6> pointInteraction(double x, double y, double Z);

// Interaction matrix of the roll feature s_phi = (R_cb)_zx (paper, eq. 9 and the L_sphi that follows):
// d(R_cb)/dt = R_cb [w]x for a static base, so d(R_cb)_zx/dt = (R_cb)_zy w_z - (R_cb)_zz w_y:
//   [ 0 0 0 0 -(R_cb)_zz (R_cb)_zy ]   (identical to the paper with R_cb = base <- optical).
Eigen::Matrix<double, 1, 6> rollInteraction(const Eigen::Matrix3d& R_cb);

// The three stacked features e_s = [x, y, (R_cb)_zx] (the desired value s* = 0): rows of pointInteraction and
// rollInteraction.
Eigen::Matrix<double, 3, 6> interactionMatrix(double x, double y, double Z, const Eigen::Matrix3d& R_cb);

// e_s = s - s* = [x, y, (R_cb)_zx] of a detection: the bounding-box centre in normalised coordinates and the
// roll feature of the current camera orientation.
Eigen::Vector3d features(const Detection& d, const CameraIntrinsics& K, const Eigen::Matrix3d& R_cb);

}  // namespace sag::vision
