// Behaviour: the stage that decides what the robot does. (robot state, perception, t) => References.
// Two kinds: ScriptBehaviour (time-triggered scenario scripts: gait start/stop, base commands, a turn task,
// an end-effector circle, visual servo from a time) and TreeBehaviour (the SAG behaviour tree of
// config/trees/*.xml). Both emit their events into the run's EventQueue.
#pragma once

#include "robot/behavior/references.h"
#include "robot/model/robot_model.h"
#include "robot/vision/perception.h"

namespace sag::behavior {

class Behaviour {
 public:
  virtual ~Behaviour() = default;
  // (model updated with st, state, perception, t) => (references). Allocation-free.
  virtual const References& tick(const RobotModel& model, const RobotState& st, const vision::PerceptionOut& p,
                                 double t) = 0;
  // What it is doing now (a phase or behaviour-tree node name; static storage).
  virtual const char* phase() const = 0;
  // A behaviour that ends (a tree whose root returned SUCCESS or FAILURE): the run can stop there.
  virtual bool finished() const { return false; }
  virtual bool succeeded() const { return false; }
  // Why it failed, if it did ("" otherwise).
  virtual const char* failure() const { return ""; }
};

}  // namespace sag::behavior
