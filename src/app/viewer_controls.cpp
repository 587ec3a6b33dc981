#include "app/viewer_controls.h"

#include <algorithm>

namespace sag::app {

behavior::Teleop initialTeleop(const locomotion::BaseCommand& scenario_command) {
  behavior::Teleop t;
  t.active = true;
  t.base = scenario_command;
  behavior::zeroVelocity(t);
  return t;
}

bool applyAction(ViewerAction a, ViewerControls& c, const locomotion::BaseLimits& l,
                 const behavior::TeleopSteps& s) {
  behavior::Teleop& t = c.teleop;
  const behavior::Teleop before = t;
  switch (a) {
    case ViewerAction::None: return false;
    case ViewerAction::Quit: c.quit = true; return true;
    case ViewerAction::Pause: c.paused = !c.paused; return true;
    case ViewerAction::Step:
      if (!c.paused) return false;
      ++c.steps;
      return true;
    case ViewerAction::Slower: {
      const double old = c.speed;
      c.speed = std::max(ViewerControls::kMinSpeed, 0.5 * c.speed);
      return c.speed != old;
    }
    case ViewerAction::Faster: {
      const double old = c.speed;
      c.speed = std::min(ViewerControls::kMaxSpeed, 2.0 * c.speed);
      return c.speed != old;
    }
    case ViewerAction::Reset: c.reset = true; return true;
    case ViewerAction::StartBehaviour:
      if (!t.active) return false;
      t.active = false;
      return true;
    case ViewerAction::ToggleInset: c.inset = !c.inset; return true;
    case ViewerAction::ToggleContactForces: c.contact_forces = !c.contact_forces; return true;
    case ViewerAction::ToggleGroundForces: c.ground_forces = !c.ground_forces; return true;
    case ViewerAction::ToggleSearchCircle: c.search_circle = !c.search_circle; return true;
    case ViewerAction::ToggleArmReferences: c.arm_references = !c.arm_references; return true;
    case ViewerAction::ToggleHelp: c.help = !c.help; return true;
    default: break;
  }
  if (!t.active) return false;  // the commands below are the teleop's
  switch (a) {
    case ViewerAction::ToggleTrot: t.trot = !t.trot; break;
    case ViewerAction::Forward: behavior::stepVx(t, +1, s, l); break;
    case ViewerAction::Backward: behavior::stepVx(t, -1, s, l); break;
    case ViewerAction::Left: behavior::stepVy(t, +1, s, l); break;
    case ViewerAction::Right: behavior::stepVy(t, -1, s, l); break;
    case ViewerAction::TurnLeft: behavior::stepYawRate(t, +1, s, l); break;
    case ViewerAction::TurnRight: behavior::stepYawRate(t, -1, s, l); break;
    case ViewerAction::ZeroVelocity: behavior::zeroVelocity(t); break;
    case ViewerAction::HeightUp: behavior::stepHeight(t, +1, s, l); break;
    case ViewerAction::HeightDown: behavior::stepHeight(t, -1, s, l); break;
    case ViewerAction::PitchDown: behavior::stepPitch(t, +1, s, l); break;
    case ViewerAction::PitchUp: behavior::stepPitch(t, -1, s, l); break;
    default: return false;
  }
  return t.trot != before.trot || t.base.vx != before.base.vx || t.base.vy != before.base.vy ||
         t.base.yaw_rate != before.base.yaw_rate || t.base.height != before.base.height ||
         t.base.pitch != before.base.pitch;
}

}  // namespace sag::app
