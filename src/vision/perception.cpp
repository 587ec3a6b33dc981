#include "vision/perception.h"

#include "common/math.h"

namespace sag::vision {

Perception::Perception(const PerceptionParams& p)
    : p_(p), segmenter_(std::make_unique<ColorSegmenter>(p.segmentation, p.width, p.height)) {}

const PerceptionOut& Perception::onFrame(const CameraImage& f) {
  PerceptionOut& o = out_;
  segmenter_->detect(f.rgb, f.depth_m, p_.K, f.stamp_s, o.det);
  o.new_frame = true;
  ++o.frames;
  o.stamp_s = f.stamp_s;
  o.seen = o.det.valid && o.det.hasDepth();
  o.seen_streak = o.seen ? o.seen_streak + 1 : 0;
  if (o.seen) {
    o.last_seen_s = f.stamp_s;
    const Eigen::Vector3d ray = f.cam_rot * o.det.p_optical;  // camera to the visible surface, world
    o.object_world = f.cam_pos + ray;
    const Eigen::Vector3d h(ray.x(), ray.y(), 0.0);
    if (p_.object_radius_m > 0 && h.norm() > 1e-6) o.object_world += 0.5 * std::sqrt(3.0) * p_.object_radius_m * h.normalized();
    const Eigen::Vector3d d = o.object_world - f.base_pos;
    o.object_base = f.base_rot.transpose() * d;
    // Horizontal frame of the capture time: the trunk's heading, z up.
    o.object_hf = rotZ(headingOf(f.base_rot)).transpose() * d;
  }
  return o;
}

}  // namespace sag::vision
