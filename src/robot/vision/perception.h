// Perception: the robot's vision computer. One delivered RGB-D frame in, what it says about the target out:
// the colour-segmented detection (segmentation.h) of the blob chosen as the target, and the object's 3-D position, computed with the camera and
// base poses of the frame's capture time (as a robot's tf would give them), in the world, base and
// horizontal frames; whether it is seen, for how many frames in a row, and when it was last seen.
// Intrinsics come in as parameters (no simulator in vision/). onFrame() allocates nothing beyond what the
// segmentation documents (one small OpenCV table per frame with the object in view).
//
// Target selection (more than one blob of the target's colour, e.g. a second blue object in the room): each
// blob of the frame (segmentation.h, Candidates) is checked against
//   size      its smaller box side s_px against the target's width at its depth, w_px = 2 r f_x / Z_axis
//             (r = object_radius_m, Z_axis = median depth + sqrt(3)/2 r, the cylinder's axis; the width of an
//             upright cylinder does not depend on the view); of the target's size when s_px / w_px lies in
//             [1 / size_ratio_max, size_ratio_max] (a blob cut by the image border, or `occluded`, hidden in
//             part by a nearer surface such as the robot's own trunk (segmentation.h): only not larger, and
//             only near where the target is expected: a sliver of anything is as narrow as the target; except
//             at first sight a blob cut by the border along one image axis only and not occluded, whose side
//             along the other axis is within partial_extent_tol of the part of the target's silhouette in
//             view (a bottle half out at the left: its whole height; the crate cut there is 1.5-1.65 times
//             taller than a bottle at its depth, a bottle 0.91-1.01, issue 24));
//   extent    (with object_height_m, at first sight: no target expected) neither box side more than
//             size_ratio_max times the target's silhouette along the same image axis: the box of the upright
//             cylinder (r, object_height_m) standing at the blob's 3-D position, its rims projected with the
//             frame's camera pose, plus a pixel for the box's quantisation. The smaller side alone misses an
//             object much larger than the target seen through a slit: the crate's top behind the robot's own
//             trunk is a strip as low as a bottle is wide but six times wider (issue 11). A blob cut by the
//             border or by a nearer surface is only smaller than its object, so the bound holds for it too. A
//             target already followed is not held to it: it may tilt (a bottle in flight or in a hand), and
//             the position gate keeps it apart from other objects;
//   position  its 3-D position (as the object's, below) against where the target is expected: the target
//             estimator's prediction (vision.target_feedforward) or else its last sighting, for memory_s after
//             that sighting, within gate_m + gate_speed_mps x the time since.
// One blob passing both is the target; several within same_object_m of the largest are parts of it (a finger or
// a hand across the bottle): the largest. Otherwise the frame has no detection and `selection` says why
// (wrong size, outside the gate, ambiguous), rather than servoing on the wrong object. A frame of a single blob
// without depth (too close or too far for the depth imager) is taken as before: colour only, not `seen`.
//
// Frame timing: beginTick(t) runs every control tick; a frame is missing when none was delivered for more than
// (k + slack) frame periods since the last one (k = 1, 2, ...; the camera's period, vision/frame_timing.h), which
// is distinct from a delivered frame without the object.
#pragma once

#include <cstdint>
#include <limits>
#include <memory>
#include <vector>

#include <Eigen/Dense>
#include <Eigen/Geometry>

#include "robot/vision/camera_model.h"
#include "robot/vision/depth_segmentation.h"
#include "robot/vision/detection.h"
#include "robot/vision/frame_timing.h"
#include "robot/vision/segmentation.h"
#include "robot/vision/target_estimator.h"

namespace sag::vision {

// Choosing the target among the blobs of its colour (vision.select.*; see the header comment).
struct TargetSelectParams {
  double size_ratio_max = 2.0;  // of the target's size: s_px / w_px in [1 / this, this], >= 1
  double gate_m = 0.3;          // position gate at the last sighting [m]
  double gate_speed_mps = 2.0;  // growth of the gate with the time since the last sighting [m/s]
  double memory_s = 3.0;        // the expected position is forgotten this long after the last sighting [s]
  double same_object_m = 0.2;   // blobs closer than this to the chosen one are parts of the same object [m]
  // A blob cut by the image border along one image axis is taken at first sight when its box side along the other
  // axis is within this fraction of the target's silhouette (ratio in [1 / (1 + tol), 1 + tol]); negative: never.
  double partial_extent_tol = 0.2;
};

// Why the last frame's detection is what it is.
enum class TargetSelection {
  None,         // no blob of the target colour
  Single,       // one blob, of the target's size and where it is expected (or nothing to check it with): taken
  Chosen,       // several blobs: the target taken by its size and position
  WrongSize,    // no blob of the target's size: none taken
  OutsideGate,  // blobs of the target's size, none near where the target is expected: none taken
  Ambiguous,    // several blobs of the target's size, nothing tells which is the target: none taken
  Partial,      // only blobs cut by the image border or a nearer surface and no sighting to continue: none
                // taken (yet)
};
const char* toString(TargetSelection s);
// A rejection: the frame had blobs of the target colour but none was taken.
inline bool rejected(TargetSelection s) {
  return s == TargetSelection::WrongSize || s == TargetSelection::OutsideGate || s == TargetSelection::Ambiguous ||
         s == TargetSelection::Partial;
}

struct PerceptionParams {
  // The object detector: the paper's colour segmentation (segmentation.h), or the objects segmented from depth and
  // scored by colour and shape (depth_segmentation.h; needs object_radius_m and object_height_m). With depth, a
  // candidate's size is the segmenter's orientation-free shape verdict, not the upright-cylinder checks below.
  enum class Detector { Color, Depth } detector = Detector::Color;
  DepthSegmentationParams depth;
  SegmentationParams segmentation;
  CameraIntrinsics K;
  int width = 640, height = 480;  // [px]
  // The target's radius (an upright cylinder; 0: none). The median depth of a cylinder seen from its side lies
  // sqrt(3)/2 r in front of its axis (half the visible points are within r/2 of the silhouette's middle), so
  // the object's position is that point moved back horizontally by sqrt(3)/2 r along the view.
  double object_radius_m = 0.0;   // [m]
  // The target's height (its colour's part: the bottle's blue body), for the extent check of the target
  // selection (0: not checked; needs object_radius_m).
  double object_height_m = 0.0;   // [m]
  // Moving-target estimation (beyond the paper, vision.target_feedforward): a Kalman filter on the 3-D
  // detections (target_estimator.h) predicts the target's image motion for the IBVS feed-forward, and a frame
  // without the object within bridge_s of the last sighting is replaced, for the servo only, by the
  // prediction projected into that frame.
  bool target_feedforward = false;
  double bridge_s = 0.2;          // [s]
  TargetEstimatorParams estimator;
  TargetSelectParams select;
  FrameTimingParams timing;  // the camera's frame period and when a frame counts as missing
  // Where the camera sees its own gripper too near for a depth (vision/self_mask.h; width x height, empty: none).
  std::vector<uint8_t> self_mask;
};

// One RGB-D frame and the poses of its capture time (world frame).
struct CameraImage {
  double stamp_s = 0;                  // capture time [s]
  const uint8_t* rgb = nullptr;        // width x height x 3, rows top-down
  const float* depth_m = nullptr;      // z-depth [m], 0 = invalid
  Eigen::Vector3d cam_pos = Eigen::Vector3d::Zero();
  Eigen::Matrix3d cam_rot = Eigen::Matrix3d::Identity();   // world <- optical
  Eigen::Vector3d base_pos = Eigen::Vector3d::Zero();
  Eigen::Matrix3d base_rot = Eigen::Matrix3d::Identity();  // world <- trunk
};

struct PerceptionOut {
  static constexpr double kNever = -std::numeric_limits<double>::infinity();
  bool new_frame = false;       // a frame was processed at this tick
  long frames = 0;              // frames processed so far
  double stamp_s = kNever;      // capture time of the last processed frame [s]
  Detection det;                // of the last processed frame
  bool seen = false;            // the last frame has the object, with depth
  int seen_streak = 0;          // consecutive frames with the object seen
  double last_seen_s = kNever;  // capture time of the last frame with the object [s]
  // The object's position at its last sighting (NaN until seen): world, trunk frame and horizontal frame of
  // that capture time [m].
  Eigen::Vector3d object_world = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  Eigen::Vector3d object_base = object_world;
  Eigen::Vector3d object_hf = object_world;
  bool everSeen() const { return std::isfinite(last_seen_s); }
  // Target feed-forward (PerceptionParams::target_feedforward; otherwise servo_det = det, the rest zero):
  TargetPrediction target;        // the filter's state at the frame's capture time, world
  Eigen::Vector3d target_rate = Eigen::Vector3d::Zero();  // the target's own image motion [x_dot, y_dot, 0] [1/s]
  Detection servo_det;            // what the visual servo uses: det, or the prediction when bridged
  bool bridged = false;           // servo_det is a prediction (the object was not in this frame)
  // Standing or lying (with object_height_m): a whole view of the target (not cut, with depth) whose points spread
  // vertically less than half its height (with the depth detector: along a level principal axis) lies on its side (a bottle knocked over); lying_streak counts such views
  // in a row at one place (within kLyingStillM of the first: a tumbling bottle in flight is not lying), views
  // standing reset it; cut views, views from closer than 0.5 m or from steeper than 60 deg above leave it as it is.
  bool lying = false;
  int lying_streak = 0;
  // A lying target's axis, world (unit, horizontal), from the depth segmenter's principal axis of the last whole
  // view whose axis lies within 45 deg of the horizontal; NaN: none (the colour detector, or upright).
  Eigen::Vector3d object_axis_world = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  Eigen::Vector3d lying_at = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());  // world [m]
  // The objects seen within nearby_m of the target (the depth detector; world), from its last sighting: what the
  // grasp's fingers must clear (behavior/grasp_clearance.h). Empty with the colour detector.
  NearbyObjects nearby;
  // Target selection of the last frame:
  TargetSelection selection = TargetSelection::None;
  int candidates = 0;             // blobs of the target colour (>= min_area_px, at most Candidates::kCapacity)
  int candidates_sized = 0;       // of them, of the target's size and in the position gate
  // Frame timing, updated by beginTick(t) (every control tick) and onFrame():
  double frame_age_s = std::numeric_limits<double>::infinity();  // since the last delivered frame [s]
  int frames_missing = 0;         // in the current gap (0 while frames arrive in time)
  long frames_missing_total = 0;  // over the run, the current gap included
  long late_gaps = 0;             // gaps with at least one missing frame, over the run
  double max_gap_s = 0;           // the longest time between two delivered frames [s]
};

class Perception {
 public:
  explicit Perception(const PerceptionParams& p);
  // (RGB-D frame, capture poses) => (the target chosen among the blobs, object position, seen/lost bookkeeping).
  // The frame counts as delivered at the time of the last beginTick() (its capture stamp without one).
  const PerceptionOut& onFrame(const CameraImage& f);
  // Marks the start of the tick at t [s]: new_frame goes false until the next onFrame(); the frame timing
  // (age, missing frames) is brought to t.
  void beginTick(double t);
  const PerceptionOut& out() const { return out_; }
  const CameraIntrinsics& intrinsics() const { return p_.K; }

 private:
  void feedForward(const CameraImage& f);
  // (the frame's candidates) => out_.det, out_.selection
  void selectTarget(const CameraImage& f);
  // The object's position (world) from a detection with depth: the visible surface's centre moved back by
  // sqrt(3)/2 r along the horizontal view (see object_radius_m); for a lying view (its points spread less than half
  // the target's height) along the view across its axis, when the axis is known.
  Eigen::Vector3d objectWorld(const Detection& d, const CameraImage& f) const;
  // The image box (width, height) [px] of the upright target cylinder with its axis centred at p_world, seen
  // from the frame's camera; NaN when a rim point is not in front of the camera.
  // clip: only the points projected into that image region count (the part of the target in view).
  Eigen::Vector2d silhouette(const Eigen::Vector3d& p_world, const CameraImage& f,
                             const Eigen::AlignedBox2d& clip = kWholePlane) const;
  static inline const Eigen::AlignedBox2d kWholePlane{
      Eigen::Vector2d::Constant(-std::numeric_limits<double>::infinity()),
      Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity())};
  // A blob cut by the image border along one image axis only (not occluded): whether its box side along the
  // other axis matches that of the part of the target's silhouette in view, within select.partial_extent_tol
  // (the target half in view).
  bool uncutExtentMatches(const Detection& d, const Eigen::Vector3d& p_world, const CameraImage& f) const;
  bool sizeMatches(Detection& d, const Eigen::Vector3d& pos, const CameraImage& f, bool expected, bool& partial) const;
  void updateTiming(double t);
  void updateLying(const CameraImage& f);  // (out_.det, object_world) => (lying, lying_streak, lying_at)
  void updateAxis(const CameraImage& f);   // (out_.det) => object_axis_world
  static constexpr double kNearbyM = 0.3;                // [m]
  static constexpr double kLyingStillM = 0.15;           // [m]
  static constexpr double kLyingMinDepthM = 0.5;         // [m]
  static constexpr double kLyingMaxElevationDeg = 60.0;  // the view below the horizontal [deg]

  PerceptionParams p_;
  std::unique_ptr<ColorSegmenter> segmenter_;
  std::unique_ptr<DepthSegmenter> depth_segmenter_;  // vision.detector=depth
  Candidates cand_;
  FrameTiming timing_;
  double now_s_ = std::numeric_limits<double>::quiet_NaN();  // of the last beginTick()
  TargetEstimator estimator_;
  PerceptionOut out_;
};

}  // namespace sag::vision
