// A detection of the target object in one RGB-D frame (colour segmentation, paper Sec. III-B / IV).
#pragma once

#include <cmath>
#include <limits>

#include <Eigen/Dense>

namespace sag::vision {

struct Detection {
  bool valid = false;            // a blob of the target colour was found
  double stamp_s = 0;            // capture time of the frame [s]
  int bbox_x = 0, bbox_y = 0, bbox_w = 0, bbox_h = 0;  // bounding box of the blob [px]
  Eigen::Vector2d center_px = Eigen::Vector2d::Zero();  // centre of the bounding box (u, v) [px]
  double area_px = 0;            // blob area [px^2]
  bool at_border = false;        // the box touches the image border: the centre is biased inwards
  bool occluded = false;         // a side of the blob borders a nearer surface: cut, like at the border
                                 // (vision/segmentation.h, occluder_margin_m)
  double depth_m = std::numeric_limits<double>::quiet_NaN();  // median z-depth of valid blob pixels [m]
  int depth_samples = 0;         // valid depth pixels used
  Eigen::Vector3d p_optical = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
                                 // deprojected centre at depth_m, optical frame (z fwd, x right, y down) [m]
  // The blob's smaller box side over the target's expected width at its depth (vision/perception.h, target
  // selection); NaN when not known (no depth, no target radius, or not computed).
  double size_ratio = std::numeric_limits<double>::quiet_NaN();
  // The larger of the box's sides over the target's silhouette along the same image axis, its box projected
  // from the blob's 3-D position (vision/perception.h, target selection); NaN when not computed.
  double extent_ratio = std::numeric_limits<double>::quiet_NaN();
  // The spread of the blob's 3-D points along the world's up, 10th to 90th percentile (segmentation.h) [m]: an
  // upright bottle seen whole 0.8 of its height, one lying down at most 0.8 of its diameter; NaN: not computed.
  double vertical_extent_m = std::numeric_limits<double>::quiet_NaN();
  // Depth segmentation (vision/depth_segmentation.h; NaN / false from the colour segmenter): the fraction of the
  // object's pixels of the target's colour; its silhouette's principal extents at its depth, larger and smaller
  // [m]; whether they fit the target's (shape_checked: judged by the segmenter, not by vision/perception.h's
  // upright-cylinder test); the principal axis of its 3-D points, optical frame (unit; sign arbitrary).
  double colour_fraction = std::numeric_limits<double>::quiet_NaN();
  double extent_major_m = std::numeric_limits<double>::quiet_NaN();
  double extent_minor_m = std::numeric_limits<double>::quiet_NaN();
  bool shape_checked = false;
  bool shape_ok = false;
  Eigen::Vector3d axis_optical = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  bool hasDepth() const { return depth_samples > 0 && std::isfinite(depth_m); }
};

}  // namespace sag::vision
