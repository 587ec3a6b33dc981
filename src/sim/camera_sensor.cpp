#include "sim/camera_sensor.h"

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace sag::sim {

namespace {
// One 32-bit seed per (seed, frame number): SplitMix64's finaliser, so that neighbouring frames' generators
// start far apart (std::seed_seq would do as well but allocates).
uint32_t frameSeed(uint64_t seed, long number) {
  uint64_t z = seed * 0x9E3779B97F4A7C15ull + static_cast<uint64_t>(number) + 0x9E3779B97F4A7C15ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return static_cast<uint32_t>(z ^ (z >> 31));
}
}  // namespace

CameraSensor::CameraSensor(const CameraSensorParams& p)
    : p_(p), rng_(p.seed), fault_rng_(p.seed + kFaultSeedOffset) {
  // Enough buffers for every frame in flight during the latency, plus the one being delivered.
  const int in_flight = static_cast<int>(std::ceil(p.totalLatency() * p.rate_hz)) + 2;
  ring_.resize(in_flight);
}

bool CameraSensor::capture(const RgbdFrame& rendered, double t, const Eigen::Vector3d& cam_pos,
                           const Eigen::Matrix3d& cam_rot, const Eigen::Vector3d& base_pos,
                           const Eigen::Matrix3d& base_rot) {
  const int slot = begin(t, cam_pos, cam_rot, base_pos, base_rot);
  if (slot < 0) return false;
  RgbdFrame& f = ring_[slot].image;
  f.width = rendered.width;
  f.height = rendered.height;
  f.rgb.assign(rendered.rgb.begin(), rendered.rgb.end());  // no reallocation at a fixed size
  f.depth_m.assign(rendered.depth_m.begin(), rendered.depth_m.end());
  develop(slot);
  return true;
}

int CameraSensor::begin(double t, const Eigen::Vector3d& cam_pos, const Eigen::Matrix3d& cam_rot,
                        const Eigen::Vector3d& base_pos, const Eigen::Matrix3d& base_rot) {
  next_capture_ += 1.0 / p_.rate_hz;
  const long number = captured_++;
  if (p_.drop_probability > 0 && uni_(rng_) < p_.drop_probability) {
    ++dropped_;
    return -1;
  }
  if (p_.fault_drop_probability > 0 && uni_(fault_rng_) < p_.fault_drop_probability) {
    ++dropped_;
    return -1;
  }
  if (count_ == static_cast<int>(ring_.size())) {  // the oldest was never delivered: overwrite it
    head_ = (head_ + 1) % ring_.size();
    --count_;
    ++overwritten_;
  }
  const int slot = (head_ + count_) % ring_.size();
  CameraFrame& f = ring_[slot];
  ++count_;
  f.stamp_s = t;
  f.number = number;
  f.cam_pos = cam_pos;
  f.cam_rot = cam_rot;
  f.base_pos = base_pos;
  f.base_rot = base_rot;
  return slot;
}

void CameraSensor::develop(int slot) {
  CameraFrame& f = ring_[slot];
  // This frame's own generators: the same noise whichever thread develops it, and in whatever order.
  std::mt19937 g(frameSeed(p_.seed, f.number));
  std::normal_distribution<float> gauss(0.0f, 1.0f);
  float* depth = f.image.depth_m.data();
  const size_t n = f.image.depth_m.size();
  for (size_t i = 0; i < n; ++i) {
    const float z = depth[i];
    float out = z;
    if (p_.noise_scale > 0) out = z + static_cast<float>(depthRms(z)) * gauss(g);
    depth[i] = (z < p_.min_depth_m || z > p_.max_depth_m) ? 0.0f : out;  // no return: invalid
  }
  if (p_.hole_fraction > 0) {
    std::mt19937 fg(frameSeed(p_.seed + kFaultSeedOffset, f.number));
    punchHoles(f.image, fg);
  }
}

void CameraSensor::punchHoles(RgbdFrame& f, std::mt19937& g) const {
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
    const int c = pixel(g), cx = c % w, cy = c / w;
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

int CameraSensor::dueSlot(double t) const {
  if (count_ == 0 || t + 1e-9 < ring_[head_].stamp_s + p_.totalLatency()) return -1;
  return head_;
}

const CameraFrame* CameraSensor::deliver(double t) {
  if (dueSlot(t) < 0) return nullptr;
  const CameraFrame& f = ring_[head_];
  head_ = (head_ + 1) % ring_.size();
  --count_;
  ++delivered_;
  return &f;
}

}  // namespace sag::sim
