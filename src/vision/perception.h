// Perception: the robot's vision computer. One delivered RGB-D frame in, what it says about the target out:
// the colour-segmented detection (segmentation.h) and the object's 3-D position, computed with the camera and
// base poses of the frame's capture time (as a robot's tf would give them), in the world, base and
// horizontal frames; whether it is seen, for how many frames in a row, and when it was last seen.
// Intrinsics come in as parameters (no simulator in vision/). onFrame() allocates nothing beyond what the
// segmentation documents (one small OpenCV table per frame with the object in view).
#pragma once

#include <cstdint>
#include <limits>
#include <memory>

#include <Eigen/Dense>

#include "vision/camera_model.h"
#include "vision/detection.h"
#include "vision/segmentation.h"
#include "vision/target_estimator.h"

namespace sag::vision {

struct PerceptionParams {
  SegmentationParams segmentation;
  CameraIntrinsics K;
  int width = 640, height = 480;  // [px]
  // The target's radius (an upright cylinder; 0: none). The median depth of a cylinder seen from its side lies
  // sqrt(3)/2 r in front of its axis (half the visible points are within r/2 of the silhouette's middle), so
  // the object's position is that point moved back horizontally by sqrt(3)/2 r along the view.
  double object_radius_m = 0.0;   // [m]
  // Moving-target estimation (beyond the paper, vision.target_feedforward): a Kalman filter on the 3-D
  // detections (target_estimator.h) predicts the target's image motion for the IBVS feed-forward, and a frame
  // without the object within bridge_s of the last sighting is replaced, for the servo only, by the
  // prediction projected into that frame.
  bool target_feedforward = false;
  double bridge_s = 0.2;          // [s]
  TargetEstimatorParams estimator;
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
};

class Perception {
 public:
  explicit Perception(const PerceptionParams& p);
  // (RGB-D frame, capture poses) => (detection, object position, seen/lost bookkeeping)
  const PerceptionOut& onFrame(const CameraImage& f);
  // Marks the start of a tick: new_frame goes false until the next onFrame().
  void beginTick() { out_.new_frame = false; }
  const PerceptionOut& out() const { return out_; }
  const CameraIntrinsics& intrinsics() const { return p_.K; }

 private:
  void feedForward(const CameraImage& f);

  PerceptionParams p_;
  std::unique_ptr<ColorSegmenter> segmenter_;
  TargetEstimator estimator_;
  PerceptionOut out_;
};

}  // namespace sag::vision
