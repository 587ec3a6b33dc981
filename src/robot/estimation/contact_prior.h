// The gait's schedule as a prior on each foot's contact, fused with the force's evidence by ContactEstimator (as
// Bledt et al. 2018, "Contact model fusion for event-based locomotion", MIT Cheetah 3, fuse the phase with the
// force): likely in stance (and standing), unlikely in mid-swing, even odds at the scheduled liftoff and
// touchdown, across transition_s (a Gaussian in time) on either side of them in the swing. A foot overdue for its
// touchdown (late search) is at even odds.
#pragma once

#include <array>

#include "robot/locomotion/gait.h"

namespace sag::estimation {

struct ContactPriorParams {
  double stance = 0.9;          // P(contact) in the schedule's stance and standing, (0, 1)
  double swing = 0.1;           // P(contact) in mid-swing, (0, 1)
  double transition_s = 0.03;   // the prior's rise from mid-swing to even odds at liftoff and touchdown [s]
};

using ContactPrior = std::array<double, kNumLegs>;

inline ContactPrior evenOdds() { return {0.5, 0.5, 0.5, 0.5}; }

// (the gait's state at the last tick) => P(contact) of each foot by the schedule.
ContactPrior contactPrior(const locomotion::GaitState& gait, const ContactPriorParams& p);
// No gait (the posture controller): every foot scheduled down.
ContactPrior standingPrior(const ContactPriorParams& p);

}  // namespace sag::estimation
