// failure_frame.png: what the run looked like when it failed, one external view framing the robot and the object
// (as the video's) at the last tick, captioned with the time, the phase and the reason. Written by every run that
// fails, video or not, so that a campaign or a benchmark can show its failed trials side by side
// (app/benchmark.h's contact sheet).
#pragma once

#include <string>

#include <mujoco/mujoco.h>

#include "app/scenario.h"
#include "app/tick_record.h"

namespace sag::app {

// False, with `error`, when the frame cannot be rendered or written.
bool writeFailureFrame(const std::string& png_path, const Scenario& s, const mjModel* m, const mjData* d,
                       const TickRecord& last, const std::string& reason, std::string* error);

}  // namespace sag::app
