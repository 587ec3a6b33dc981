// Colour segmentation of the target object (the blue bottle) in an RGB-D frame: the robot's object detector
// (paper, Sec. III-B: "the object is detected by colour segmentation"; its bounding-box centre is the IBVS
// feature and its depth the feature depth).
//
// Pipeline of detect(), into buffers allocated in the constructor:
//   RGB -> HSV (cv::cvtColor, OpenCV 8-bit HSV: H in 0..180, S and V in 0..255)
//   -> mask of the HSV box (per-channel look-up tables, bit-identical to cv::inRange; a hue range with
//      h_min > h_max wraps round 180, e.g. red)
//   -> opening (removes specks and slivers thinner than open_px) then closing (fills holes and gaps
//      narrower than close_px, e.g. a specular highlight) with square structuring elements (separable
//      binary erosion/dilation, bit-identical to cv::erode / cv::dilate with their default border),
//      computed only in the box of the selected pixels grown by a margin (same result, a fraction of the
//      cost when the object is small; an image without the colour stops after the threshold)
//   -> connected components, 8-connectivity (cv::connectedComponents) and per-label area and box
//   -> the components of at least min_area_px pixels, largest first (detectAll(), a fixed-capacity list:
//      the target is chosen among them by its expected size and 3-D position, vision/perception.h), or the
//      LARGEST one (detect()); none: no detection
//   -> bounding box, its centre, and the median z-depth of each kept component's pixels with a valid depth
//      (exact; std::nth_element on the values of the histogram bins that hold the middle, so that a blob
//      filling the image costs no more than a pass over its depths)
//   -> the occlusion flag (occluder_margin_m): a depth probe just outside each column's and row's end pixels,
//      beyond the closing's reach; a side whose probes read a surface nearer than the blob (or the robot's
//      own gripper, setSelfMask()) is cut, as at the image border
//   -> with the world's up direction (detectAll()), the blob's vertical extent from its depths (standing or
//      lying, vision/perception.h).
//
// Border: the morphology treats outside the image as neutral (as OpenCV's default border does), so the
// closing joins a blob that comes within close_px/2 pixels of an edge to that edge; at_border is then set.
// That errs on the safe side: the box of a blob that close to the edge may be cut already.
//
// Pixel convention (as vision/camera_model.h, OpenCV): pixel (u, v) covers [u - 0.5, u + 0.5] x
// [v - 0.5, v + 0.5], its centre at the integer coordinates. A box of bbox_w pixels starting at column
// bbox_x spans the continuous interval [bbox_x - 0.5, bbox_x + bbox_w - 0.5], whose middle is
// bbox_x + (bbox_w - 1) / 2: that is center_px.x() (and likewise in v). For a silhouette symmetric about
// a point, the box centre is that point to within half a pixel of quantisation.
//
// Allocations per detect() (measured with tests/support/alloc_counter.h): only cv::connectedComponents'
// own work buffers, which it cannot take from the caller: 3 per call with OpenCV's default (TBB) threading
// whatever the thread count (2..16 tried: the label-equivalence table plus its parallel version's
// per-stripe bookkeeping), 1 when OpenCV runs single-threaded, 0 for an image without the target colour
// (no labelling). Everything else is allocation-free. The all-OpenCV pipeline (cv::inRange,
// cv::erode/dilate, cv::connectedComponentsWithStats) allocated 62 times per frame on this 2-core
// machine and grew with the thread count: inRange 1 (an AutoBuffer), each erode/dilate 9 (its filter
// engine), connectedComponentsWithStats 12 per thread + 1 (2 single-threaded), plus 4 whenever the number
// of components changes (its outputs are resized). That is why the threshold, the morphology and the
// per-label statistics are done here; tests/test_segmentation.cpp checks them bit for bit against
// cv::inRange, cv::morphologyEx and cv::connectedComponentsWithStats.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include <Eigen/Dense>
#include <opencv2/core.hpp>

#include "robot/vision/camera_model.h"
#include "robot/vision/detection.h"

namespace sag::vision {

struct SegmentationParams {
  // HSV box of the target colour, OpenCV 8-bit ranges (H 0..180, S and V 0..255), bounds inclusive.
  // The bottle's material rgba (0.05, 0.20, 0.85) has H = 228.75 deg -> 114, S = 0.94 -> 240; scaling a
  // colour by the lighting changes neither. Rendered in the arena (home pose, 0.6-3 m, the robot facing
  // four ways, so lit and shaded sides) every bottle-body pixel measures H 114-115, S 227-242, V 76-229,
  // and every other pixel S <= 26 (floor, walls, the robot's greys) or, for the stool's wood, H ~ 14
  // (tests/test_segmentation.cpp, DefaultHsvBoxSelectsExactlyTheBottleBody). Hence: hue 114 +- 15 (room
  // for a real camera's white balance, away from cyan 90 and violet 140); S >= 120, half the bottle's
  // and far above any grey or blue-grey; V >= 40, below the darkest shaded bottle pixel but above the
  // near-black where hue is noise.
  int h_min = 100, h_max = 130;
  int s_min = 120, s_max = 255;
  int v_min = 40, v_max = 255;
  // Morphological clean-up: side of the square structuring element [px] (0 or 1 = off). Opening first
  // (removes specks), then closing (fills small holes and gaps).
  int open_px = 3;
  int close_px = 5;
  double min_area_px = 40;  // smaller components are not a detection [px]
  // Depth pixels outside [depth_min_m, depth_max_m] (or non-finite) are not used for the depth statistic;
  // the background reads the far plane, which lies beyond depth_max_m by default.
  double depth_min_m = 0.1, depth_max_m = 10.0;
  // A blob is `occluded` (vision/detection.h) when one side of its outline borders a surface more than this
  // nearer than its median depth (0: not checked) [m]. The robot's own trunk or arm in front of an object
  // leaves only part of it in view, as the image border does. The margin is well above the depth noise of a
  // blob's neighbourhood (the D435i law at 3 m, 2x: 7 cm per pixel) and below the gap between the trunk and
  // what the camera sees past it (0.4 m and more); a hand holding the bottle, or the stool's seat below it,
  // touches it and is within the margin.
  double occluder_margin_m = 0.2;
};

// Every blob of the target colour in one frame with at least min_area_px pixels, largest first (equal areas in
// raster order of their first pixel): the candidates for the target. A fixed capacity, so that a frame
// allocates nothing; blobs beyond it (the smallest) are counted in `overflow`, not stored.
struct Candidates {
  static constexpr int kCapacity = 8;
  std::array<Detection, kCapacity> det;  // det[0 .. count): each filled as detect() fills its one detection
  int count = 0;
  int overflow = 0;
};

// The bit table of the RGB colours whose HSV (OpenCV's 8-bit conversion) lies in p's box (r << 16 | g << 8 | b),
// made once per box for the process (~50 ms) and shared while in use.
std::shared_ptr<const std::vector<uint64_t>> rgbInBox(const SegmentationParams& p);
inline bool inBox(const uint64_t* table, const uint8_t* rgb) {
  const uint32_t i = static_cast<uint32_t>(rgb[0]) << 16 | static_cast<uint32_t>(rgb[1]) << 8 | rgb[2];
  return (table[i >> 6] >> (i & 63)) & 1;
}

class ColorSegmenter {
 public:
  // Images passed to detect() must be width x height. Allocates every buffer detect() uses. Throws
  // std::invalid_argument for a non-positive size or inconsistent parameters.
  ColorSegmenter(const SegmentationParams& params, int width, int height);

  // rgb: width*height*3 bytes, R G B, rows top-down (sim::RgbdFrame::rgb). depth_m: width*height metric
  // z-depths aligned to rgb, or nullptr (colour only: depth_m NaN, depth_samples 0, p_optical NaN).
  // Finds the largest blob of the target colour and fills `out` (see vision/detection.h); out.stamp_s is
  // set to stamp_s in every case. Returns out.valid. With no blob (or the largest below min_area_px) every
  // other field of `out` is reset to its default.
  bool detect(const uint8_t* rgb, const float* depth_m, const CameraIntrinsics& K, double stamp_s,
              Detection& out);
  // The same pipeline, keeping every blob of at least min_area_px pixels (up to Candidates::kCapacity, largest
  // first), each with its box, centre, border flag and median depth: out.det[0] is what detect() returns.
  // Returns out.count.
  // up_optical: the world's up in the camera's optical frame (unit), for each blob's vertical_extent_m; NaN: not
  // computed.
  int detectAll(const uint8_t* rgb, const float* depth_m, const CameraIntrinsics& K, double stamp_s,
                Candidates& out, const Eigen::Vector3d& up_optical = Eigen::Vector3d::Constant(NAN));

  // The same description of blobs labelled elsewhere (vision/depth_segmentation.h): labels CV_32SC1 width x height,
  // 1 .. n_labels - 1 the blobs, 0 none. Returns out.count; keptLabel(i) is out.det[i]'s label.
  int describeLabels(const cv::Mat& labels, int n_labels, const float* depth_m, const CameraIntrinsics& K,
                     double stamp_s, Candidates& out, const Eigen::Vector3d& up_optical);
  int keptLabel(int i) const { return kept_[static_cast<size_t>(i)]; }

  // Pixels where the robot sees its own body too near for a depth (vision/self_mask.h): width x height bytes,
  // non-zero there. A probe of the occlusion check on such a pixel is a nearer surface. Empty: none. Set-up
  // only (copies); throws std::invalid_argument for a wrong size.
  void setSelfMask(const std::vector<uint8_t>& mask);

  // The cleaned-up binary mask (CV_8UC1, 255 = target colour) of the last detect(), for overlays/debugging.
  const cv::Mat& mask() const { return mask_; }
  const SegmentationParams& params() const { return p_; }
  int width() const { return w_; }
  int height() const { return h_; }

 private:
  SegmentationParams p_;
  int w_, h_;
  cv::Mat mask_;    // CV_8UC1, final mask
  cv::Mat tmp_;     // CV_8UC1, morphology: result of the row pass
  cv::Mat labels_;  // CV_32SC1
  // One bit per RGB colour (index r << 16 | g << 8 | b): whether OpenCV's HSV of it lies in the box. Made from
  // cv::cvtColor over all 2^24 colours (~50 ms, shared by segmenters of the same box), it selects exactly the
  // pixels that cvtColor and the box would, at one lookup a pixel instead of the conversion.
  std::shared_ptr<const std::vector<uint64_t>> rgb_in_box_;
  // Per-label area and box, sized for the most labels an 8-connected w x h image can have.
  std::vector<int> area_, x0_, x1_, y0_, y1_;
  std::vector<float> depth_buf_;  // w*h, the blob's valid depths for the median
  std::vector<uint8_t> col_any_;  // w, 255 where a column holds a selected pixel
  std::vector<int> hist_;         // depth histogram for the median
  std::vector<uint8_t> self_;     // w*h, the robot's own body too near for a depth; empty: none

  std::array<int, Candidates::kCapacity> kept_{};  // the labels of the last detectAll's candidates
  // Clears out for a frame of stamp_s.
  static void reset(Candidates& out, double stamp_s);
  // Area and box of each label of labels_ within roi_ (labels 1 .. n - 1).
  void labelStats(int n);
  // The kCapacity largest of labels 1 .. n - 1 of at least min_area_px, described into out, largest first.
  int keepLargest(int n, const float* depth_m, const CameraIntrinsics& K, Candidates& out);
  // Steps 1-3 (colour, clean-up, blobs) into mask_/labels_ and the per-label statistics; the number of labels
  // (background included), 0 without a pixel of the colour. roi_ is the labelled region.
  int segment(const uint8_t* rgb);
  // Box, centre, border flag, median depth and occlusion flag of label l into `out` (valid).
  void describe(int l, const float* depth_m, const CameraIntrinsics& K, Detection& out);
  // Whether a side of label l's outline is hidden by a nearer surface: probed just outside each column's top
  // and bottom pixel and each row's leftmost and rightmost one, a side is cut when at least
  // kOccludedMinProbes and kOccludedFraction of its probes with a depth read nearer than depth - margin.
  bool occludedSide(int l, const float* depth_m, double depth) const;
  // The spread of label l's points along up_optical_, 10th to 90th percentile [m] (a cylinder of height h standing:
  // 0.8 h seen from the side; lying: at most 0.8 of its diameter); NaN with fewer than 2 points with a depth.
  double verticalExtent(int l, const float* depth_m, const CameraIntrinsics& K, const Detection& d);
  Eigen::Vector3d up_optical_ = Eigen::Vector3d::Constant(NAN);  // of the current detectAll()
  static constexpr int kOccludedMinProbes = 3;       // a few noisy pixels are not an occluder
  static constexpr double kOccludedFraction = 0.3;   // of the side's probes with a depth
  cv::Rect roi_;
};

// Draw a detection on an RGB (top-down, 3 bytes/pixel) image in place: the bounding box (yellow, or orange
// when it touches the border) and a cross at the box centre. Does nothing for an invalid detection.
void drawDetection(uint8_t* rgb, int width, int height, const Detection& det);

}  // namespace sag::vision
