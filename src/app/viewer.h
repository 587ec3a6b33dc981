// `sag view [SCENARIO]`: the interactive viewer. The same stages as `sag run` (perception => behaviour =>
// whole-body controller, the same scenario files, --set and --seed), paced to real time in a GLFW window drawn
// with MuJoCo's mjv/mjr; a slow-motion factor when the machine cannot keep up. The keyboard drives the base
// (behavior/teleop.h) until 'G' starts the scenario's behaviour; the mouse moves the camera and pushes bodies
// (MuJoCo's perturbation: a force through World::setPerturbation, never a pose). The eye-in-hand camera is
// rendered in the window's own GL context (MuJoCo 2.2 binds GL once per process: no sim::Renderer here) and
// fed to the robot through sim::CameraSensor exactly as the runner does. Keys: docs/viewer.md, or 'H'.
#pragma once

#include <string>

#include "app/scenario.h"

namespace sag::app {

struct ViewerOptions {
  std::string state_file;  // rewritten once a second (JSON: time, base, command, supervisor, push); "": none
  double fps = 30;         // at most this many window frames per second [Hz]
  double speed = 1.0;      // the slow-motion factor at start (simulated s per wall s), 1/64..4
  int width = 1280, height = 800;  // window size [px]
};

// True when this sag was built with GLFW (otherwise runViewer throws InputError saying so).
bool viewerAvailable();

// Runs until the window is closed, Esc, or SIGINT/SIGTERM (a StopSignals must be installed for those).
// Throws InputError (exit code 2) when there is no display (no $DISPLAY, glfwInit or the window fails: the
// message says how to run it under Xvfb) or when sag was built without GLFW. Returns 0.
int runViewer(const Scenario& s, const ViewerOptions& o);

}  // namespace sag::app
