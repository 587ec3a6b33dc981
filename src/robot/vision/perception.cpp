#include "robot/vision/perception.h"

#include <algorithm>
#include <stdexcept>

#include "common/math.h"

namespace sag::vision {

const char* toString(TargetSelection s) {
  switch (s) {
    case TargetSelection::None: return "none";
    case TargetSelection::Single: return "single";
    case TargetSelection::Chosen: return "chosen";
    case TargetSelection::WrongSize: return "wrong size";
    case TargetSelection::OutsideGate: return "outside the gate";
    case TargetSelection::Ambiguous: return "ambiguous";
    case TargetSelection::Partial: return "cut by the border or a nearer surface";
  }
  return "?";
}

Perception::Perception(const PerceptionParams& p)
    : p_(p),
      segmenter_(std::make_unique<ColorSegmenter>(p.segmentation, p.width, p.height)),
      timing_(p.timing),
      estimator_(p.estimator) {
  segmenter_->setSelfMask(p.self_mask);
  if (p.detector == PerceptionParams::Detector::Depth) {
    if (!(p.object_radius_m > 0) || !(p.object_height_m >= 2 * p.object_radius_m)) {
      throw std::invalid_argument("vision.detector=depth needs the target's size: vision.object_radius_m > 0 and "
                                  "vision.object_height_m >= its diameter");
    }
    depth_segmenter_ = std::make_unique<DepthSegmenter>(p.depth, p.segmentation, p.object_height_m,
                                                        2 * p.object_radius_m, p.width, p.height);
    depth_segmenter_->setSelfMask(p.self_mask);
  }
  std::vector<uint8_t>().swap(p_.self_mask);  // the segmenter holds it: free this copy
}

void Perception::updateTiming(double t) {
  PerceptionOut& o = out_;
  o.frame_age_s = timing_.age(t);
  o.frames_missing = timing_.missing(t);
  o.frames_missing_total = timing_.totalMissing(t);
  o.late_gaps = timing_.lateGaps(t);
  o.max_gap_s = timing_.maxGap(t);
}

void Perception::beginTick(double t) {
  out_.new_frame = false;
  now_s_ = t;
  updateTiming(t);
}

Eigen::Vector3d Perception::objectWorld(const Detection& d, const CameraImage& f) const {
  const Eigen::Vector3d ray = f.cam_rot * d.p_optical;  // camera to the visible surface, world
  Eigen::Vector3d p = f.cam_pos + ray;
  const Eigen::Vector3d& a = out_.object_axis_world;
  if (a.allFinite() && d.vertical_extent_m < 0.5 * p_.object_height_m && p_.object_radius_m > 0) {
    const Eigen::Vector3d across = ray - ray.dot(a) * a;  // a lying cylinder: its visible side faces the view
    if (across.norm() > 1e-6) return p + 0.5 * std::sqrt(3.0) * p_.object_radius_m * across.normalized();
  }
  const Eigen::Vector3d h(ray.x(), ray.y(), 0.0);
  if (p_.object_radius_m > 0 && h.norm() > 1e-6) p += 0.5 * std::sqrt(3.0) * p_.object_radius_m * h.normalized();
  return p;
}

Eigen::Vector2d Perception::silhouette(const Eigen::Vector3d& p_world, const CameraImage& f,
                                       const Eigen::AlignedBox2d& clip) const {
  constexpr int kRim = 16;        // points per ring: the circle's extent to within 1 - cos(pi / 16) = 2% of r
  // Rings along the axis: the two rims hold the extremes of the whole silhouette (a projection maps the convex
  // hull of the rims to that of their images); a clipped one also needs the part between them, within 2.5 cm.
  const bool whole = clip.min() == kWholePlane.min() && clip.max() == kWholePlane.max();
  const int rings = whole ? 2 : 9;
  constexpr double kMinZ = 0.05;  // [m]
  const double r = p_.object_radius_m, half_h = 0.5 * p_.object_height_m;
  const Eigen::Matrix3d optical_world = f.cam_rot.transpose();
  Eigen::AlignedBox2d box;  // empty
  for (int ring = 0; ring < rings; ++ring) {
    const double z = -half_h + 2.0 * half_h * ring / (rings - 1);
    for (int k = 0; k < kRim; ++k) {
      const double a = 2.0 * M_PI * k / kRim;
      const Eigen::Vector3d pc = optical_world * (p_world + Eigen::Vector3d(r * std::cos(a), r * std::sin(a), z) - f.cam_pos);
      if (!(pc.z() > kMinZ)) return Eigen::Vector2d::Constant(std::numeric_limits<double>::quiet_NaN());
      const Eigen::Vector2d uv = p_.K.project(pc);
      if (clip.contains(uv)) box.extend(uv);
    }
  }
  if (box.isEmpty()) return Eigen::Vector2d::Constant(std::numeric_limits<double>::quiet_NaN());
  return box.sizes();
}

bool Perception::uncutExtentMatches(const Detection& d, const Eigen::Vector3d& p_world, const CameraImage& f) const {
  if (d.occluded || !(p_.object_height_m > 0) || !(p_.select.partial_extent_tol >= 0)) return false;
  const bool cut_u = d.bbox_x == 0 || d.bbox_x + d.bbox_w == p_.width;   // left or right border
  const bool cut_v = d.bbox_y == 0 || d.bbox_y + d.bbox_h == p_.height;  // top or bottom border
  if (cut_u == cut_v) return false;  // both axes cut (a corner), or neither (an occlusion)
  // The target's silhouette within the box's columns (cut at the left or right) or rows (at the top or bottom):
  // the part of it in view, whose extent along the other axis the box must have. (Its position, from the cut
  // box, lies nearer the image's middle than the target's: the part in view is the same size.)
  constexpr double kInf = std::numeric_limits<double>::infinity();
  const Eigen::Vector2d lo(d.bbox_x - 0.5, d.bbox_y - 0.5), hi(d.bbox_x + d.bbox_w - 0.5, d.bbox_y + d.bbox_h - 0.5);
  const Eigen::AlignedBox2d clip = cut_u ? Eigen::AlignedBox2d(Eigen::Vector2d(lo.x(), -kInf), Eigen::Vector2d(hi.x(), kInf))
                                         : Eigen::AlignedBox2d(Eigen::Vector2d(-kInf, lo.y()), Eigen::Vector2d(kInf, hi.y()));
  const Eigen::Vector2d ext = silhouette(p_world, f, clip) + Eigen::Vector2d::Ones();  // + a pixel of quantisation
  if (!ext.allFinite()) return false;
  const double tol = 1.0 + p_.select.partial_extent_tol;
  const double uncut = cut_u ? d.bbox_h / ext.y() : d.bbox_w / ext.x();
  return uncut >= 1.0 / tol && uncut <= tol;
}

const PerceptionOut& Perception::onFrame(const CameraImage& f) {
  PerceptionOut& o = out_;
  const double t_delivery = std::isfinite(now_s_) ? now_s_ : f.stamp_s;
  timing_.onFrame(t_delivery);
  updateTiming(t_delivery);
  if (depth_segmenter_) {
    depth_segmenter_->detectAll(f.rgb, f.depth_m, p_.K, f.stamp_s, f.cam_rot, cand_);
  } else {
    segmenter_->detectAll(f.rgb, f.depth_m, p_.K, f.stamp_s, cand_, f.cam_rot.transpose() * Eigen::Vector3d::UnitZ());
  }
  selectTarget(f);
  o.new_frame = true;
  ++o.frames;
  o.stamp_s = f.stamp_s;
  o.seen = o.det.valid && o.det.hasDepth();
  o.seen_streak = o.seen ? o.seen_streak + 1 : 0;
  if (o.seen) {
    o.last_seen_s = f.stamp_s;
    updateAxis(f);
    o.object_world = objectWorld(o.det, f);
    if (depth_segmenter_) {
      const int u = static_cast<int>(std::lround(o.det.center_px.x()));
      const int v = static_cast<int>(std::lround(o.det.center_px.y()));
      depth_segmenter_->nearby(o.object_world - f.cam_pos, kNearbyM, u, v, o.nearby);
      for (int i = 0; i < o.nearby.count; ++i) {
        NearbyObject& n = o.nearby.obj[static_cast<size_t>(i)];
        n.centre += f.cam_pos;
        n.top_m += f.cam_pos.z();
      }
    }
    const Eigen::Vector3d d = o.object_world - f.base_pos;
    o.object_base = f.base_rot.transpose() * d;
    // Horizontal frame of the capture time: the trunk's heading, z up.
    o.object_hf = rotZ(headingOf(f.base_rot)).transpose() * d;
  }
  updateLying(f);
  o.servo_det = o.det;
  o.bridged = false;
  if (p_.target_feedforward) feedForward(f);
  return o;
}

void Perception::updateAxis(const CameraImage& f) {
  const Detection& d = out_.det;
  if (!d.shape_checked || d.at_border || d.occluded || !d.axis_optical.allFinite()) return;
  const Eigen::Vector3d a = f.cam_rot * d.axis_optical;
  const double horizontal = a.head<2>().norm();
  out_.object_axis_world = horizontal >= std::sqrt(0.5) ? Eigen::Vector3d(a.x() / horizontal, a.y() / horizontal, 0)
                                                        : Eigen::Vector3d::Constant(NAN);
}

void Perception::updateLying(const CameraImage& f) {
  PerceptionOut& o = out_;
  const Detection& d = o.det;
  o.lying = false;
  if (!o.seen || d.at_border || d.occluded || !std::isfinite(d.vertical_extent_m) || !(p_.object_height_m > 0)) return;
  // Seen from above, a standing bottle shows more of its top: no verdict from closer than kLyingMinDepthM or
  // steeper than kLyingMaxElevationDeg (there its side still holds two thirds of its points: 0.75 of its height
  // between the percentiles).
  const Eigen::Vector3d ray = f.cam_rot * d.p_optical;  // to the visible surface, world
  if (d.depth_m < kLyingMinDepthM || -ray.z() > std::tan(kLyingMaxElevationDeg * M_PI / 180.0) * ray.head<2>().norm()) {
    return;
  }
  // With the depth detector the view's principal axis must lie level too: the top of an upright bottle seen over
  // an obstacle spreads as little as a lying one, but along the vertical.
  o.lying = d.vertical_extent_m < 0.5 * p_.object_height_m && (!d.shape_checked || o.object_axis_world.allFinite());
  if (!o.lying) {
    o.lying_streak = 0;
  } else if (o.lying_streak > 0 && (o.object_world - o.lying_at).norm() <= kLyingStillM) {
    ++o.lying_streak;
  } else {
    o.lying_streak = 1;
    o.lying_at = o.object_world;
  }
}

// Whether a blob with depth, at `pos`, has the target's size (its size_ratio and extent_ratio are set);
// `partial`: refused as cut by the border or hidden in part, at first sight.
bool Perception::sizeMatches(Detection& d, const Eigen::Vector3d& pos, const CameraImage& f, bool expected,
                             bool& partial) const {
  const TargetSelectParams& sp = p_.select;
  if (p_.object_radius_m <= 0) return true;
  const bool cut = d.at_border || d.occluded;  // only part of the object in view: only not larger
  if (d.shape_checked) {  // the depth segmenter's verdict, from any side (a lying target too)
    if (cut && !expected && !(uncutExtentMatches(d, pos, f) && d.shape_ok)) {
      partial = true;
      return false;
    }
    return d.shape_ok;
  }
  const double z_axis = d.depth_m + 0.5 * std::sqrt(3.0) * p_.object_radius_m;
  const double w_px = 2.0 * p_.object_radius_m * p_.K.fx / z_axis;
  d.size_ratio = std::min(d.bbox_w, d.bbox_h) / w_px;
  bool size_ok = d.size_ratio <= sp.size_ratio_max && (cut || d.size_ratio * sp.size_ratio_max >= 1.0);
  if (p_.object_height_m > 0) {
    const Eigen::Vector2d ext = silhouette(pos, f);  // NaN (behind the camera): no bound from it
    if (ext.allFinite()) {
      d.extent_ratio = std::max(d.bbox_w / (ext.x() + 1.0), d.bbox_h / (ext.y() + 1.0));
      // At first sight only: a target being followed may tilt (in flight, in a hand) and keeps its
      // place by the position gate.
      if (!expected) size_ok = size_ok && d.extent_ratio <= sp.size_ratio_max;
    }
  }
  // A blob hidden in part by something nearer, or cut by the border on both image axes, has no size to go
  // by (a sliver of anything is as narrow as the target): it is taken only as the continuation of a
  // sighting, near where the target is expected. One cut by the border along one axis only keeps its
  // extent along the other: taken when that matches the target's silhouette (a bottle half in view).
  if (cut && !expected && !(uncutExtentMatches(d, pos, f) && size_ok)) {
    partial = true;
    return false;
  }
  return size_ok;
}

void Perception::selectTarget(const CameraImage& f) {
  PerceptionOut& o = out_;
  const TargetSelectParams& sp = p_.select;
  const int n = cand_.count;
  o.candidates = n;
  o.candidates_sized = 0;
  o.det = Detection{};
  o.det.stamp_s = f.stamp_s;
  if (n == 0) {
    o.selection = TargetSelection::None;
    return;
  }

  // Where the target is expected: the filter's prediction, else its last sighting, while remembered.
  const double since = f.stamp_s - o.last_seen_s;  // +inf before the first sighting
  bool expected = o.everSeen() && since <= sp.memory_s;
  Eigen::Vector3d p_exp = o.object_world;
  if (expected && p_.target_feedforward) {
    const TargetPrediction pred = estimator_.predict(f.stamp_s);
    if (pred.valid) p_exp = pred.p;
  }
  const double gate = sp.gate_m + sp.gate_speed_mps * std::max(0.0, since);

  // Size and position of each blob; `ok` are those of the target's size, in the gate.
  std::array<bool, Candidates::kCapacity> ok{};
  std::array<Eigen::Vector3d, Candidates::kCapacity> pos;
  int with_depth = 0, sized = 0, partial = 0;
  for (int i = 0; i < n; ++i) {
    Detection& d = cand_.det[i];
    if (!d.hasDepth()) continue;
    ++with_depth;
    pos[i] = objectWorld(d, f);
    bool cut_partial = false;
    const bool size_ok = sizeMatches(d, pos[i], f, expected, cut_partial);
    partial += cut_partial;
    sized += size_ok;
    ok[i] = size_ok && (!expected || (pos[i] - p_exp).norm() <= gate);
    o.candidates_sized += ok[i];
  }

  if (n == 1 && with_depth == 0) {  // a single blob without depth: colour only, as it always was
    o.det = cand_.det[0];
    o.selection = TargetSelection::Single;
    return;
  }
  if (o.candidates_sized == 0) {
    o.selection = with_depth == 0        ? TargetSelection::Ambiguous  // several blobs, none to size or place
                  : partial == with_depth ? TargetSelection::Partial
                  : sized == 0           ? TargetSelection::WrongSize
                                         : TargetSelection::OutsideGate;
    return;
  }
  // The one nearest the expected position, else the largest (candidates come largest first).
  int best = -1;
  double best_dist = std::numeric_limits<double>::infinity();
  for (int i = 0; i < n; ++i) {
    if (!ok[i]) continue;
    const double dist = expected ? (pos[i] - p_exp).norm() : 0.0;
    if (best < 0 || dist < best_dist) best = i, best_dist = dist;
  }
  // Parts of one object lie within same_object_m of each other: the largest of them stands for it.
  int largest = best;
  for (int i = 0; i < n; ++i) {
    if (!ok[i] || i == best) continue;
    if ((pos[i] - pos[best]).norm() > sp.same_object_m) {
      o.selection = TargetSelection::Ambiguous;
      return;
    }
    largest = std::min(largest, i);
  }
  o.det = cand_.det[largest];
  o.selection = n == 1 ? TargetSelection::Single : TargetSelection::Chosen;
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
