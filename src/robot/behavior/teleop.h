// Teleop: base commands from a person (the viewer's keyboard, app/viewer.cpp) in place of the behaviour's.
// While active, the Robot (robot/robot.h) does not tick the behaviour: the whole-body controller gets the same
// References with this base command and trot, the arm held at its home reference, no visual servo. The
// behaviour starts when the teleop hands over (active = false) and ticks from then on.
#pragma once

#include <algorithm>

#include "robot/locomotion/base_planner.h"

namespace sag::behavior {

struct Teleop {
  bool active = false;
  locomotion::BaseCommand base;  // velocity, heading rate, height and pitch, horizontal frame
  bool trot = false;
};

// The size of one key press on each command.
struct TeleopSteps {
  double v_mps = 0.1, yaw_radps = 0.1, height_m = 0.01, pitch_rad = 0.02;
};

// One press: adds `n` steps (n = +1 / -1) to a command, clamped to the controller's limits (the planner's
// locomotion.limits: what it would clamp itself, and flag).
inline void stepVx(Teleop& t, int n, const TeleopSteps& s, const locomotion::BaseLimits& l) {
  t.base.vx = std::clamp(t.base.vx + n * s.v_mps, -l.max_vx, l.max_vx);
}
inline void stepVy(Teleop& t, int n, const TeleopSteps& s, const locomotion::BaseLimits& l) {
  t.base.vy = std::clamp(t.base.vy + n * s.v_mps, -l.max_vy, l.max_vy);
}
inline void stepYawRate(Teleop& t, int n, const TeleopSteps& s, const locomotion::BaseLimits& l) {
  t.base.yaw_rate = std::clamp(t.base.yaw_rate + n * s.yaw_radps, -l.max_yaw_rate, l.max_yaw_rate);
}
inline void stepHeight(Teleop& t, int n, const TeleopSteps& s, const locomotion::BaseLimits& l) {
  t.base.height = std::clamp(t.base.height + n * s.height_m, l.min_height, l.max_height);
}
inline void stepPitch(Teleop& t, int n, const TeleopSteps& s, const locomotion::BaseLimits& l) {
  t.base.pitch = std::clamp(t.base.pitch + n * s.pitch_rad, -l.max_pitch, l.max_pitch);
}
inline void zeroVelocity(Teleop& t) { t.base.vx = t.base.vy = t.base.yaw_rate = 0; }

}  // namespace sag::behavior
