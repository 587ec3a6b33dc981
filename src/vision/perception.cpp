#include "vision/perception.h"

#include "common/math.h"

namespace sag::vision {

Perception::Perception(const PerceptionParams& p)
    : p_(p),
      segmenter_(std::make_unique<ColorSegmenter>(p.segmentation, p.width, p.height)),
      estimator_(p.estimator) {}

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
  o.servo_det = o.det;
  o.bridged = false;
  if (p_.target_feedforward) feedForward(f);
  return o;
}

void Perception::feedForward(const CameraImage& f) {
  PerceptionOut& o = out_;
  if (o.seen) estimator_.onMeasurement(f.stamp_s, o.object_world);
  o.target = estimator_.predict(f.stamp_s);
  o.target_rate.setZero();
  if (!o.target.valid) return;
  // The prediction in this frame's optical frame (capture-time camera pose).
  const Eigen::Vector3d p_c = f.cam_rot.transpose() * (o.target.p - f.cam_pos);
  const Eigen::Vector3d v_c = f.cam_rot.transpose() * o.target.v;
  if (!(p_c.z() > 0.05)) return;  // behind or at the camera: nothing to feed forward
  o.target_rate = targetFeatureRate(p_c, v_c);
  if (o.seen || !std::isfinite(o.last_seen_s) || f.stamp_s - o.last_seen_s > p_.bridge_s) return;
  // Bridge: the servo gets the predicted object centre, as a detection of this frame.
  Detection& d = o.servo_det;
  d = Detection{};
  d.valid = true;
  d.stamp_s = f.stamp_s;
  d.center_px = Eigen::Vector2d(p_.K.fx * p_c.x() / p_c.z() + p_.K.cx, p_.K.fy * p_c.y() / p_c.z() + p_.K.cy);
  d.depth_m = p_c.z();
  d.depth_samples = 1;
  d.p_optical = p_c;
  o.bridged = true;
}

}  // namespace sag::vision
