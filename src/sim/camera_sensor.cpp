#include "sim/camera_sensor.h"

#include <algorithm>
#include <cmath>

namespace sag::sim {

CameraSensor::CameraSensor(const CameraSensorParams& p)
    : p_(p), rng_(p.seed), fault_rng_(p.seed + kFaultSeedOffset) {
  // Enough buffers for every frame in flight during the latency, plus the one being delivered.
  const int in_flight = static_cast<int>(std::ceil(p.totalLatency() * p.rate_hz)) + 2;
  ring_.resize(in_flight);
}

bool CameraSensor::capture(const RgbdFrame& rendered, double t, const Eigen::Vector3d& cam_pos,
                           const Eigen::Matrix3d& cam_rot, const Eigen::Vector3d& base_pos,
                           const Eigen::Matrix3d& base_rot) {
  next_capture_ += 1.0 / p_.rate_hz;
  ++captured_;
  if (p_.drop_probability > 0 && uni_(rng_) < p_.drop_probability) {
    ++dropped_;
    return false;
  }
  if (p_.fault_drop_probability > 0 && uni_(fault_rng_) < p_.fault_drop_probability) {
    ++dropped_;
    return false;
  }
  if (count_ == static_cast<int>(ring_.size())) {  // the oldest was never delivered: overwrite it
    head_ = (head_ + 1) % ring_.size();
    --count_;
    ++overwritten_;
  }
  CameraFrame& f = ring_[(head_ + count_) % ring_.size()];
  ++count_;
  f.stamp_s = t;
  f.cam_pos = cam_pos;
  f.cam_rot = cam_rot;
  f.base_pos = base_pos;
  f.base_rot = base_rot;
  f.image.width = rendered.width;
  f.image.height = rendered.height;
  f.image.rgb.assign(rendered.rgb.begin(), rendered.rgb.end());  // no reallocation at a fixed size
  f.image.depth_m.resize(rendered.depth_m.size());
  for (size_t i = 0; i < rendered.depth_m.size(); ++i) {
    const float z = rendered.depth_m[i];
    float out = z;
    if (p_.noise_scale > 0) out = z + static_cast<float>(depthRms(z)) * gauss_(rng_);
    f.image.depth_m[i] = (z < p_.min_depth_m || z > p_.max_depth_m) ? 0.0f : out;  // no return: invalid
  }
  if (p_.hole_fraction > 0) punchHoles(f.image);
  return true;
}

void CameraSensor::punchHoles(RgbdFrame& f) {
  // Holes until hole_fraction of the valid pixels read 0: single pixels, or discs about random pixels (a disc
  // counts only the valid pixels it covers, so overlaps and the invalid background do not shrink the fraction).
  const int w = f.width, h = f.height;
  float* depth = f.depth_m.data();
  long valid = 0;
  for (long i = 0; i < static_cast<long>(f.depth_m.size()); ++i) valid += depth[i] > 0;
  const long target = std::lround(p_.hole_fraction * valid);
  std::uniform_int_distribution<int> pixel(0, w * h - 1);
  const int r = p_.hole_radius_px;
  long holes = 0;
  for (long tries = 0; holes < target && tries < 100 * (target + 1); ++tries) {  // bounded for a sparse frame
    const int c = pixel(fault_rng_), cx = c % w, cy = c / w;
    for (int y = std::max(0, cy - r); y <= std::min(h - 1, cy + r) && holes < target; ++y) {
      for (int x = std::max(0, cx - r); x <= std::min(w - 1, cx + r) && holes < target; ++x) {
        float& z = depth[y * w + x];
        if (z > 0 && (x - cx) * (x - cx) + (y - cy) * (y - cy) <= r * r) {
          z = 0.0f;
          ++holes;
        }
      }
    }
  }
}

const CameraFrame* CameraSensor::deliver(double t) {
  if (count_ == 0) return nullptr;
  const CameraFrame& f = ring_[head_];
  if (t + 1e-9 < f.stamp_s + p_.totalLatency()) return nullptr;
  head_ = (head_ + 1) % ring_.size();
  --count_;
  ++delivered_;
  return &f;
}

}  // namespace sag::sim
