#include "robot/estimation/contact_prior.h"

#include <algorithm>
#include <cmath>

namespace sag::estimation {

ContactPrior contactPrior(const locomotion::GaitState& gait, const ContactPriorParams& p) {
  ContactPrior out = standingPrior(p);
  if (!gait.trotting) return out;
  for (int l = 0; l < kNumLegs; ++l) {
    switch (gait.mode[l]) {
      case locomotion::LegMode::Stance: break;
      case locomotion::LegMode::LateSearch: out[l] = 0.5; break;
      case locomotion::LegMode::Swing: {
        const double since_liftoff = gait.swing_progress[l] * gait.swing_duration_s;
        const double edge = std::min(since_liftoff, gait.swing_time_left[l]) / p.transition_s;
        out[l] = p.swing + (0.5 - p.swing) * std::exp(-0.5 * edge * edge);
        break;
      }
    }
  }
  return out;
}

ContactPrior standingPrior(const ContactPriorParams& p) { return {p.stance, p.stance, p.stance, p.stance}; }

}  // namespace sag::estimation
