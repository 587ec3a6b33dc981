// GaitScheduler: the walking trot (paper, Sec. IV: diagonal pairs, 1.3 Hz, duty factor 0.6).
//
// One gait phase phi in [0, 1) advances at the step frequency; leg l is scheduled in stance while
// (phi + offset_l) mod 1 < duty. Touchdown is contact-aware: a swing foot that meets the ground in the
// second half of its swing becomes a stance foot at once (early touchdown); one that has not touched the
// ground when its swing time is over keeps reaching down (late touchdown) until it does, or for at most
// late_search_s. Starting begins in a four-feet window of the cycle, stopping waits for the next one, so
// no foot is ever dropped mid-swing. Load factors ramp each foot's force bounds in and out around
// touchdown and liftoff so that torques have no jump.
#pragma once

#include <array>

#include "robot/model/robot_layout.h"

namespace sag::locomotion {

struct GaitParams {
  double step_frequency_hz = 1.3;                            // cycles per second
  double duty_factor = 0.6;                                  // stance time / cycle time
  std::array<double, kNumLegs> phase_offset = {0.0, 0.5, 0.5, 0.0};  // LF RF LH RH: trot
  double early_touchdown_after = 0.5;                        // swing fraction after which contact ends a swing
  double late_search_s = 0.15;                               // max extra reach for a late touchdown [s]
  double load_ramp_s = 0.03;                                 // force ramp at touchdown and before liftoff [s]
};

enum class LegMode { Stance, Swing, LateSearch };

struct GaitState {
  bool trotting = false;
  double phase = 0;                               // gait phase phi in [0, 1)
  std::array<LegMode, kNumLegs> mode{};           // what the leg controller does
  std::array<double, kNumLegs> swing_progress{};  // 0 at liftoff .. 1 at scheduled touchdown
  std::array<double, kNumLegs> swing_time_left{}; // until scheduled touchdown [s] (0 in stance)
  std::array<double, kNumLegs> load{};            // 0..1 scale of the foot's force bounds
  std::array<bool, kNumLegs> touched_down{};      // this tick: swing -> stance
  std::array<bool, kNumLegs> lifted_off{};        // this tick: stance -> swing
  double swing_duration_s = 0, stance_duration_s = 0;
  bool isStance(int leg) const { return mode[leg] == LegMode::Stance; }
};

class GaitScheduler {
 public:
  explicit GaitScheduler(const GaitParams& p);
  void start();        // begin trotting at the next tick (from a four-feet window)
  void requestStop();  // stop at the next four-feet window
  // (dt, foot contacts) => (leg modes, phases, load ramps). Allocation-free.
  const GaitState& update(double dt, const std::array<bool, kNumLegs>& contact);
  const GaitState& state() const { return s_; }
  const GaitParams& params() const { return p_; }

 private:
  double legCycle(int leg) const;
  bool allScheduledStance(double phase) const;

  GaitParams p_;
  GaitState s_;
  bool stop_requested_ = false;
  std::array<double, kNumLegs> stance_time_{};  // since touchdown [s]
  std::array<double, kNumLegs> late_time_{};
};

}  // namespace sag::locomotion
