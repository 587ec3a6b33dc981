#include "sim/camera_sensor.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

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

// The depth noise's N(0, 1): 65536 equally likely quantiles, z_i = Phi^-1((i + 0.5) / 65536), one picked per
// pixel by 16 random bits. The marginal distribution is exact up to that discretisation (the tails end at
// 4.3 sigma); a pixel costs ~1 ns against ~25 ns for std::normal_distribution over mt19937, which was a third
// of a frame's time (docs/performance.md). Computed once per process (by bisection on erfc: ~20 ms).
constexpr int kQuantileBits = 16;
const std::vector<float>& normalQuantiles() {
  static const std::vector<float> table = [] {
    const int n = 1 << kQuantileBits;
    std::vector<float> q(n);
    for (int i = 0; i < n / 2; ++i) {
      const double u = (i + 0.5) / n;  // lower half; the upper half by symmetry
      double lo = -10, hi = 0;
      for (int k = 0; k < 44; ++k) {   // 10 / 2^44: far below float precision
        const double mid = 0.5 * (lo + hi);
        (0.5 * std::erfc(-mid / std::sqrt(2.0)) < u ? lo : hi) = mid;
      }
      q[i] = static_cast<float>(0.5 * (lo + hi));
      q[n - 1 - i] = -q[i];
    }
    return q;
  }();
  return table;
}

// SplitMix64: a fast generator for the per-pixel picks (64 bits: four picks).
struct SplitMix64 {
  uint64_t s;
  uint64_t next() {
    uint64_t z = (s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
};
}  // namespace

CameraSensor::CameraSensor(const CameraSensorParams& p)
    : p_(p), rng_(p.seed), fault_rng_(p.seed + kFaultSeedOffset) {
  if (p.noise_scale > 0) normalQuantiles();  // built here, not in the first frame
  // Enough buffers for every frame in flight during the latency, plus the one being delivered.
  const int in_flight = static_cast<int>(std::ceil(p.totalLatency() * p.rate_hz)) + 2;
  ring_.resize(in_flight);
}

bool CameraSensor::capture(const RgbdFrame& rendered, double t) {
  const int slot = begin(t);
  if (slot < 0) return false;
  RgbdFrame& f = ring_[slot].image;
  f.width = rendered.width;
  f.height = rendered.height;
  f.rgb.assign(rendered.rgb.begin(), rendered.rgb.end());  // no reallocation at a fixed size
  f.depth_m.assign(rendered.depth_m.begin(), rendered.depth_m.end());
  develop(slot);
  return true;
}

int CameraSensor::begin(double t) {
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
  return slot;
}

void CameraSensor::develop(int slot) {
  CameraFrame& f = ring_[slot];
  // This frame's own generators: the same noise whichever thread develops it, and in whatever order.
  float* depth = f.image.depth_m.data();
  const size_t n = f.image.depth_m.size();
  const float zmin = static_cast<float>(p_.min_depth_m), zmax = static_cast<float>(p_.max_depth_m);
  if (p_.noise_scale > 0) {
    const float* q = normalQuantiles().data();
    // RMS(Z) = c Z^2 (depthRms), c as a float once.
    const float c = static_cast<float>(p_.noise_scale * p_.subpixel / (p_.depth_focal_px * p_.baseline_m));
    SplitMix64 g{(static_cast<uint64_t>(frameSeed(p_.seed, f.number)) << 32) | frameSeed(p_.seed ^ 0x5EED, f.number)};
    uint64_t bits = 0;
    int left = 0;
    for (size_t i = 0; i < n; ++i) {
      const float z = depth[i];
      if (z < zmin || z > zmax) {  // no return: invalid, and no draw spent on it
        depth[i] = 0.0f;
        continue;
      }
      if (left == 0) {
        bits = g.next();
        left = 64 / kQuantileBits;
      }
      depth[i] = z + c * z * z * q[bits & ((1u << kQuantileBits) - 1)];
      bits >>= kQuantileBits;
      --left;
    }
  } else {
    for (size_t i = 0; i < n; ++i) depth[i] = (depth[i] < zmin || depth[i] > zmax) ? 0.0f : depth[i];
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
