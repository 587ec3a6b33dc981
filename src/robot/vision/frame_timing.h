// Frame timing of the camera stream as the robot sees it: when frames arrive, when one is missing, and how long a
// reference computed from the last frame may still be used (issue 11: "a late or missing camera frame: hold the
// last reference for up to N frames, then decay to zero velocity and report the loss").
//
// T = period_s (the camera's 1 / rate_hz); a = the time since the last delivered frame (its age). Then
//   the k-th frame after it (k = 1, 2, ...) is missing once a > (k + slack) T
//     (slack absorbs the delivery jitter: the 1 kHz tick rounds a 33.3 ms period to 33 or 34 ms);
//   the last frame's reference is held unchanged while at most hold_frames frames are missing,
//     a <= t_h = (hold_frames + 1 + slack) T,
//   and then decays to zero with the time constant decay_tau_s:
//     s(a) = exp(-(a - t_h) / decay_tau_s).
// A frame delivered without the object is not missing: it is a frame, and says "no object" (ibvs.h then holds
// qd = 0 at once). Before the first frame nothing is missing and nothing is held (s = 0).
// Header-only and allocation-free: safe in the 1 kHz tick.
#pragma once

#include <algorithm>
#include <climits>
#include <cmath>
#include <limits>

namespace sag::vision {

struct FrameTimingParams {
  double period_s = 1.0 / 30.0;  // the camera's frame period T [s]
  double slack = 0.5;            // a frame is missing (k + slack) T after the last one [frame periods], >= 0
  int hold_frames = 3;           // the reference is held across this many missing frames, >= 0
  double decay_tau_s = 0.1;      // then decays with this time constant [s], > 0
};

class FrameTiming {
 public:
  explicit FrameTiming(const FrameTimingParams& p = {}) : p_(p) {}

  // Forget the stream (the counters too): the next frame is the first.
  void reset() { *this = FrameTiming(p_); }

  // A frame delivered at t [s]: ends the gap since the previous one, whose missing frames join the totals.
  void onFrame(double t) {
    if (std::isfinite(last_s_)) {
      const double gap = t - last_s_;
      const int m = missingAfter(gap);
      missing_ += m;
      gaps_ += m > 0;
      max_gap_s_ = std::max(max_gap_s_, gap);
    }
    last_s_ = t;
  }

  double age(double t) const { return t - last_s_; }  // since the last frame [s]; +inf before the first
  double lastFrame() const { return last_s_; }         // delivery time of the last frame; -inf before one [s]

  // Frames missing after a gap of a [s]: the k >= 1 with a > (k + slack) T.
  int missingAfter(double a) const {
    if (!std::isfinite(a) || !(a > (1.0 + p_.slack) * p_.period_s)) return 0;
    const double k = std::ceil(a / p_.period_s - p_.slack) - 1.0;
    return k >= INT_MAX ? INT_MAX : static_cast<int>(k);
  }
  int missing(double t) const { return missingAfter(age(t)); }          // in the current gap
  long totalMissing(double t) const { return missing_ + missing(t); }   // over the stream, current gap included
  long lateGaps(double t) const { return gaps_ + (missing(t) > 0); }    // gaps with a missing frame
  double maxGap(double t) const {                                        // longest gap so far [s]
    return std::isfinite(last_s_) ? std::max(max_gap_s_, age(t)) : 0.0;
  }

  // Holding time t_h = (hold_frames + 1 + slack) T [s].
  double holdTime() const { return (p_.hold_frames + 1.0 + p_.slack) * p_.period_s; }
  // The factor on the last frame's reference at t: exactly 1 while held, then exp(-(a - t_h) / tau); 0 before
  // the first frame.
  double holdScale(double t) const {
    const double a = age(t);
    if (!std::isfinite(a)) return 0.0;
    const double t_h = holdTime();
    return a <= t_h ? 1.0 : std::exp(-(a - t_h) / p_.decay_tau_s);
  }
  const FrameTimingParams& params() const { return p_; }

 private:
  FrameTimingParams p_;
  double last_s_ = -std::numeric_limits<double>::infinity();
  long missing_ = 0;  // in the gaps closed so far
  long gaps_ = 0;
  double max_gap_s_ = 0;
};

}  // namespace sag::vision
