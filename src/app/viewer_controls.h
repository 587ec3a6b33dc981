// The viewer's controls as data (app/viewer.cpp maps GLFW keys to these actions): what a key press does to
// the teleop commands, the pacing and the overlays. No GLFW here, so the logic is tested without a display.
#pragma once

#include <string>

#include "robot/behavior/teleop.h"
#include "robot/locomotion/base_planner.h"

namespace sag::app {

enum class ViewerAction {
  None, Quit, Pause, Step, Slower, Faster, Reset,
  ToggleTrot, Forward, Backward, Left, Right, TurnLeft, TurnRight, ZeroVelocity,
  HeightUp, HeightDown, PitchDown, PitchUp,  // PitchDown: the nose down (+pitch, REP-103)
  StartBehaviour, ToggleInset, ToggleContactForces, ToggleGroundForces, ToggleSearchCircle, ToggleArmReferences,
  ToggleHelp,
};

// What the keys set: the teleop (until the behaviour starts), the pacing and what is drawn.
struct ViewerControls {
  behavior::Teleop teleop;            // active until 'G' hands over to the scenario's behaviour
  bool paused = false;
  int steps = 0;                      // single steps requested while paused (one control tick each)
  double speed = 1.0;                 // wanted simulated seconds per wall second (the slow-motion factor)
  bool reset = false, quit = false;   // requests, taken by the viewer's loop
  bool inset = true, contact_forces = false, ground_forces = false, search_circle = false, arm_references = false;
  bool help = false;
  static constexpr double kMinSpeed = 1.0 / 64, kMaxSpeed = 4.0;
};

// Teleop at the scenario's start: active, no trot, no velocity, the height and pitch of the scenario's
// command (behaviour.command.*, what its behaviour starts from).
behavior::Teleop initialTeleop(const locomotion::BaseCommand& scenario_command);

// Applies one key press. Velocity, height and pitch commands move by one step, clamped to `limits` (and only
// while the teleop drives: once the behaviour runs they are its own). Returns false when nothing changed.
bool applyAction(ViewerAction a, ViewerControls& c, const locomotion::BaseLimits& limits,
                 const behavior::TeleopSteps& steps = {});

}  // namespace sag::app
