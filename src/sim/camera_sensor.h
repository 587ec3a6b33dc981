// CameraSensor: what makes the rendered eye-in-hand image a D435i-like sensor (configurable per scenario).
//  - frame rate: frames are taken at rate_hz (default 30 Hz);
//  - latency: a frame is delivered latency_s after it was taken (default one frame, 1/30 s);
//  - depth noise: zero-mean Gaussian with the Intel RMS law RMS(Z) = Z^2 * subpixel / (f_depth * B)
//    (facts 4.1: subpixel 0.08, B = 50 mm, f_depth = 390 px for the 640x480 depth imager), times noise_scale
//    (measured noise on walls is 3-5x this floor); depth outside [min_depth_m, max_depth_m] reads 0 (invalid);
//  - dropped frames: each frame is lost with drop_probability;
//  - overwritten frames: a frame still in the ring (not yet delivered) when a new one needs its buffer is lost.
// Every captured frame ends as one of: delivered, dropped (by the sensor or a fault), overwritten, or still in
// flight (queued): captured() = delivered() + dropped() + overwritten() + inFlight().
// Faults (faults.camera.*, off by default): extra drops (fault_drop_probability, an independent second draw), extra
// latency (fault_latency_s, added to latency_s) and depth holes: a fraction of the valid depth pixels set to 0
// (invalid, as a D435i reads on dark, shiny or thin surfaces), in discs of hole_radius_px (0: single pixels).
// Deterministic: the drops come from one generator seeded by the scenario seed and the fault's drops from a second
// one (seed + kFaultSeedOffset), drawn in capture order; a frame's depth noise and holes from generators seeded by
// the seed (or the fault's) and the frame's number, so that a frame developed on any thread, in any order, is the
// same frame, and turning a fault on leaves the nominal noise and drops as they were.
// Frames are kept in a fixed ring of buffers: no allocation after the first frames.
#pragma once

#include <random>
#include <vector>

#include <Eigen/Dense>

#include "sim/renderer.h"

namespace sag::sim {

struct CameraSensorParams {
  double rate_hz = 30.0;
  double latency_s = 1.0 / 30.0;
  double subpixel = 0.08;
  double baseline_m = 0.050;
  double depth_focal_px = 390.0;
  double noise_scale = 1.0;
  double min_depth_m = 0.2;   // D435i min-Z: closer reads 0 (no depth)
  double max_depth_m = 10.0;  // beyond its range (and the background) reads 0
  double drop_probability = 0.0;
  double fault_drop_probability = 0.0;  // faults.camera.drop_probability, [0, 0.5]
  double fault_latency_s = 0.0;         // faults.camera.latency_s [s], [0, 0.15]
  double hole_fraction = 0.0;           // faults.camera.depth_hole_fraction, [0, 0.5]
  int hole_radius_px = 0;               // faults.camera.depth_hole_radius_px [px], 0..50
  unsigned seed = 0;
  double totalLatency() const { return latency_s + fault_latency_s; }
};

// A delivered frame and its capture time (the robot places it with its own pose at that time, robot/robot.h).
struct CameraFrame {
  double stamp_s = 0;
  RgbdFrame image;
  long number = 0;  // 0, 1, ...: the frame's place among the captured frames (dropped ones included)
};

class CameraSensor {
 public:
  explicit CameraSensor(const CameraSensorParams& p);
  // True when a frame is due at time t (the caller then renders and calls capture()).
  bool due(double t) const { return t + 1e-9 >= next_capture_; }
  // Takes the rendered frame: applies the depth noise, or drops it. Returns false if dropped.
  bool capture(const RgbdFrame& rendered, double t);
  // capture() in two steps, for a frame rendered off the physics thread (sim/rendered_camera.h):
  //  begin() (the caller's thread, in capture order): counts the frame and draws its drop; returns -1 if dropped,
  //    else the ring slot that holds it (overwriting the oldest undelivered frame when the ring is full: see
  //    slotToOverwrite());
  //  the renderer fills image(slot), then develop(slot) adds the depth noise and holes (any thread; touches only
  //    that slot); the slot must be developed before deliver() hands it out.
  int begin(double t);
  RgbdFrame& image(int slot) { return ring_[slot].image; }
  void develop(int slot);
  // The slot the next begin() overwrites if it keeps the frame (the ring is full), or -1.
  int slotToOverwrite() const { return count_ == static_cast<int>(ring_.size()) ? head_ : -1; }
  // The slot deliver(t) would hand out, or -1.
  int dueSlot(double t) const;
  int ringSize() const { return static_cast<int>(ring_.size()); }
  // The oldest frame whose delivery time has come, or nullptr. Valid until the next capture()/begin().
  const CameraFrame* deliver(double t);
  long captured() const { return captured_; }
  long dropped() const { return dropped_; }
  static constexpr unsigned kFaultSeedOffset = 0xCA3E7A01;
  long delivered() const { return delivered_; }
  long overwritten() const { return overwritten_; }
  long inFlight() const { return count_; }
  double depthRms(double z) const { return p_.noise_scale * z * z * p_.subpixel / (p_.depth_focal_px * p_.baseline_m); }

 private:
  CameraSensorParams p_;
  std::mt19937 rng_;        // the drops, in capture order
  std::mt19937 fault_rng_;  // the fault's drops, in capture order
  std::uniform_real_distribution<double> uni_{0.0, 1.0};
  void punchHoles(RgbdFrame& f, std::mt19937& g) const;
  std::vector<CameraFrame> ring_;
  int head_ = 0, count_ = 0;  // queued frames: ring_[head_ .. head_ + count_)
  double next_capture_ = 0;
  long captured_ = 0, dropped_ = 0, delivered_ = 0, overwritten_ = 0;
};

}  // namespace sag::sim
