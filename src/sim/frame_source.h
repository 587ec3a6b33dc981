// FrameSource: where the robot's camera frames come from in a simulation: rendered on threads
// (sim::RenderedCamera, `sag run`) or in the viewer's window (`sag view`). app::Simulation asks it, once per
// tick, for the frame whose delivery time has come and, at the camera's rate, to capture the world.
#pragma once

#include <mujoco/mujoco.h>

#include "sim/camera_sensor.h"

namespace sag::sim {

class FrameSource {
 public:
  virtual ~FrameSource() = default;
  virtual bool due(double t) const = 0;                   // a capture is due at t [s]
  virtual void capture(const mjData* d, double t) = 0;    // takes the world's camera image at t
  virtual const CameraFrame* deliver(double t) = 0;       // the frame whose delivery time has come, or nullptr
};

}  // namespace sag::sim
