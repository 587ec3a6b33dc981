// Object segmentation from depth (issue 27, vision.detector=depth): the objects standing on a support, each scored
// by the target's colour and by its size and shape. Robust to light: what makes a segment is geometry; the colour
// only votes, in a box wide in value (hue and saturation do not change when the light dims or brightens).
//
// Pipeline of detectAll(), into buffers allocated in the constructor (PCL allocates inside its calls):
//   depth -> median filter 5x5 (the D435i's noise, Z^2 0.0041 m^-1, is 3.7 cm a pixel at 3 m) -> an organised
//   cloud in the gravity frame of the camera (z up, from the robot's estimate of the camera's attitude);
//   -> support planes: RANSAC (pcl::SACSegmentation, SACMODEL_PERPENDICULAR_PLANE about up) on every
//      plane_stride-th pixel whose surface faces up (its normal, from the neighbours plane_stride away, within
//      facing_up_deg of up: in a level view a row of a wall is as flat in height as a table), up to max_planes
//      horizontal planes of at least min_plane_points each (the floor, the table or the seat the target stands on); a
//      pixel is on a plane when it lies within the plane's threshold of its height and next to that plane's inliers in
//      the image;
//   -> objects: pcl::OrganizedConnectedComponentSegmentation of the pixels off the planes, two neighbours joined
//      when their points lie within cluster_tolerance_m + 3 x sqrt(2) x the filtered depth's noise;
//   -> each cluster of at least min_cluster_px pixels: the fraction of its pixels of the target's colour
//      (colour_fraction); those of at least min_colour_fraction are candidates, described as the colour
//      segmenter describes a blob (segmentation.h: box, centre, median depth, border, occlusion, vertical extent);
//   -> shape (orientation-free): the silhouette's principal extents (2-D PCA of its pixels, sqrt(12) sigma, at the
//      median depth) against the target's: its smaller extent at most (1 + shape_tol) x the target's width, its
//      larger at most (1 + shape_tol) x the target's length; and the 3-D principal axis of the cluster's points
//      (the axis a lying bottle is to be grasped across).
// The target's box-shaped same-colour look-alike (a 0.15 x 0.10 x 0.12 m box) is at least 0.10 m wide from any
// side: wider than the bottle's 0.066 m by more than the tolerance.
#pragma once

#include <Eigen/Dense>
#include <array>
#include <memory>
#include <opencv2/core.hpp>
#include <vector>

#include "robot/vision/camera_model.h"
#include "robot/vision/detection.h"
#include "robot/vision/segmentation.h"

namespace sag::vision {

struct DepthSegmentationParams {
  double max_range_m = 4.0;          // points farther than this are not segmented [m]
  int plane_stride = 4;              // RANSAC on every plane_stride-th pixel both ways [px]
  int max_planes = 4;                // horizontal support planes looked for
  int min_plane_points = 20;         // of the strided pixels, for a plane to count
  double plane_threshold_m = 0.015;  // RANSAC inlier distance, and the least plane band of a pixel [m]
  double plane_max_tilt_deg = 8.0;   // a support's normal within this of up [deg]
  double facing_up_deg = 35.0;       // RANSAC's samples: the local surface's normal within this of up [deg]
  int normal_baseline_px = 2;        // the normal from the neighbours this far either way [px]
  double min_plane_extent_m = 0.15;  // a support's inliers spread at least this far both ways (sqrt(12) sigma) [m]
  int ransac_iterations = 100;
  double cluster_tolerance_m = 0.02;  // neighbours' distance that joins them, plus 3 sqrt(2) x the noise [m]
  double depth_rms_per_m2 = 0.0041;   // the camera's depth noise law RMS = this x Z^2 (D435i: 0.08 / (390 x 0.05))
  int min_cluster_px = 40;
  double min_colour_fraction = 0.5;  // of a cluster's pixels with a depth, of the target's colour
  // The colour vote's box: the colour segmenter's hue and saturation, with value from v_min (dim light).
  int v_min = 10;
  double shape_tol = 0.3;  // fraction of the target's extents
};

// An object seen near the target (grasp_clearance.h): a vertical cylinder round its points. Fixed capacity.
struct NearbyObject {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();  // of its points [m]
  double radius_m = 0;                               // its farthest point from the centre, horizontally [m]
  double top_m = 0;                                  // its highest point's height [m]
};
struct NearbyObjects {
  static constexpr int kCapacity = 8;
  std::array<NearbyObject, kCapacity> obj{};
  int count = 0;
};

class DepthSegmenter {
 public:
  // seg: the colour box (hue, saturation) and the blob description's parameters (depth range, occluder margin).
  // target_length_m / target_width_m: the target's largest and smallest full extents (the bottle: its height and
  // diameter). Throws std::invalid_argument for inconsistent parameters.
  DepthSegmenter(const DepthSegmentationParams& p, const SegmentationParams& seg, double target_length_m,
                 double target_width_m, int width, int height);
  ~DepthSegmenter();

  // cam_rot: world <- optical rotation of the frame's capture (only its attitude is used). Fills out as
  // ColorSegmenter::detectAll does, each candidate with its colour_fraction, shape extents and shape_ok. Returns
  // out.count.
  int detectAll(const uint8_t* rgb, const float* depth_m, const CameraIntrinsics& K, double stamp_s,
                const Eigen::Matrix3d& cam_rot, Candidates& out);
  // The robot's own gripper in view (vision/self_mask.h): its pixels are no object.
  void setSelfMask(const std::vector<uint8_t>& mask) {
    describer_.setSelfMask(mask);
    self_ = mask;
  }
  // Of the last detectAll()'s objects (any colour, at least min_cluster_px, at most max_radius_m across), those whose
  // centre lies within within_m of `point` horizontally, but not the one at pixel (u, v) (the target's own), in the
  // camera's gravity frame (z up, origin at the camera; add the camera's position for the world). Returns
  // out.count (the nearest kCapacity).
  int nearby(const Eigen::Vector3d& point, double within_m, int u, int v, NearbyObjects& out,
             double max_radius_m = 0.3) const;

  // Of the last detectAll(): each pixel's object label (0: none), CV_32SC1; out.det[i]'s is labelOf(i).
  const cv::Mat& labels() const { return labels_; }
  int labelOf(int i) const { return describer_.keptLabel(i); }
  int planesFound() const { return planes_; }

 private:
  struct Impl;  // PCL's types stay out of this header
  std::unique_ptr<Impl> impl_;
  DepthSegmentationParams p_;
  double length_m_, width_m_;
  int w_, h_;
  ColorSegmenter describer_;  // describes each candidate's pixels as a blob
  std::shared_ptr<const std::vector<uint64_t>> colour_;
  cv::Mat labels_;
  std::vector<uint8_t> self_;  // w x h, the robot's own gripper; empty: none
  int planes_ = 0;

  // The steps of detectAll(): the filtered depth into the cloud (camera's gravity frame); the support planes; their
  // pixels out of the cloud; the connected clusters of the rest; the colour vote into labels_ and the fractions.
  void buildCloud(const float* depth_m, const CameraIntrinsics& K, const Eigen::Matrix3d& cam_rot);
  void findPlanes();
  void dropPlanePixels();
  void cluster();
  void voteByColour(const uint8_t* rgb);
  double horizontalSpread(
      const std::vector<int>& idx) const;  // of these points: sqrt(12) x the smaller sigma [m]  // from the cloud: the
                                           // planes and the strided pixels' plane ids
  void shapeOf(int label, const CameraIntrinsics& K, Detection& d) const;
};

}  // namespace sag::vision
