#include "robot/locomotion/gait.h"

#include <algorithm>
#include <cmath>

namespace sag::locomotion {

GaitScheduler::GaitScheduler(const GaitParams& p) : p_(p) {
  s_.mode.fill(LegMode::Stance);
  s_.load.fill(1.0);
  const double T = 1.0 / p_.step_frequency_hz;
  s_.swing_duration_s = (1.0 - p_.duty_factor) * T;
  s_.stance_duration_s = p_.duty_factor * T;
  stance_time_.fill(1.0);
}

double GaitScheduler::legCycle(int leg) const {
  const double c = s_.phase + p_.phase_offset[leg];
  return c - std::floor(c);
}

bool GaitScheduler::allScheduledStance(double phase) const {
  for (int l = 0; l < kNumLegs; ++l) {
    const double c = phase + p_.phase_offset[l];
    if (c - std::floor(c) >= p_.duty_factor) return false;
  }
  return true;
}

void GaitScheduler::start() {
  if (s_.trotting) {
    stop_requested_ = false;
    return;
  }
  // Start at the beginning of a four-feet window: the pair with offset 0 is at the start of its stance.
  s_.phase = 0.0;
  s_.trotting = true;
  stop_requested_ = false;
}

void GaitScheduler::requestStop() {
  if (s_.trotting) stop_requested_ = true;
}

const GaitState& GaitScheduler::update(double dt, const std::array<bool, kNumLegs>& contact) {
  s_.touched_down.fill(false);
  s_.lifted_off.fill(false);
  const double swing_T = s_.swing_duration_s;

  if (s_.trotting) {
    const double next = s_.phase + dt * p_.step_frequency_hz;
    s_.phase = next - std::floor(next);
    // Stop only when every foot is down and scheduled in stance.
    if (stop_requested_ && allScheduledStance(s_.phase)) {
      bool all_down = true;
      for (int l = 0; l < kNumLegs; ++l) all_down &= s_.mode[l] == LegMode::Stance;
      if (all_down) {
        s_.trotting = false;
        stop_requested_ = false;
      }
    }
  }

  for (int l = 0; l < kNumLegs; ++l) {
    const double c = legCycle(l);
    const bool sched_swing = s_.trotting && c >= p_.duty_factor;
    const double progress = sched_swing ? (c - p_.duty_factor) / (1.0 - p_.duty_factor) : 0.0;
    LegMode& mode = s_.mode[l];
    switch (mode) {
      case LegMode::Stance:
        // Lift off only at the start of the scheduled swing (not after an early touchdown late in it).
        if (sched_swing && progress < 0.5) {
          mode = LegMode::Swing;
          s_.lifted_off[l] = true;
        }
        break;
      case LegMode::Swing:
        if (contact[l] && progress >= p_.early_touchdown_after) {
          mode = LegMode::Stance;  // early touchdown
        } else if (!sched_swing) {
          mode = LegMode::LateSearch;  // swing time over, no ground yet
          late_time_[l] = 0;
        }
        break;
      case LegMode::LateSearch:
        late_time_[l] += dt;
        if (contact[l] || late_time_[l] >= p_.late_search_s) mode = LegMode::Stance;
        break;
    }
    // Book-keeping of the stance timer and the swing progress.
    if (mode == LegMode::Stance) {
      if (s_.swing_progress[l] > 0) {  // just landed
        s_.touched_down[l] = true;
        stance_time_[l] = 0;
      }
      stance_time_[l] += dt;
      s_.swing_progress[l] = 0;
      s_.swing_time_left[l] = 0;
    } else if (mode == LegMode::Swing) {
      s_.swing_progress[l] = std::max(progress, 1e-9);
      s_.swing_time_left[l] = (1.0 - progress) * swing_T;
    } else {
      s_.swing_progress[l] = 1.0;
      s_.swing_time_left[l] = 0;
    }

    // Load factor: ramp in after touchdown, out before the scheduled liftoff.
    double load = 0.0;
    if (mode == LegMode::Stance) {
      load = std::min(1.0, stance_time_[l] / p_.load_ramp_s);
      if (s_.trotting) {
        const double to_liftoff = (p_.duty_factor - c) / p_.step_frequency_hz;  // c < duty in stance
        if (c < p_.duty_factor) load = std::min(load, std::clamp(to_liftoff / p_.load_ramp_s, 0.0, 1.0));
      }
    }
    s_.load[l] = load;
  }
  return s_;
}

}  // namespace sag::locomotion
