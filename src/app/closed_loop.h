// ClosedLoop: the robot's side of one 1 kHz tick, as `sag run` (runner.cpp) and `sag view` (viewer.cpp) both
// run it, in one place so that the two cannot drift apart:
//   measure (the truth) => state faults (the estimate the controllers get) => the controller's model =>
//   the stages (perception on the frame delivered at this tick => behaviour => whole-body controller) =>
//   actuator faults => the motors' command.
// The caller owns what lies around it: which camera frame arrives, the record of the tick, the camera's capture
// and the world's step. Both fault kinds are skipped when off, so a nominal run is the same bit for bit.
#pragma once

#include "app/scenario.h"
#include "app/stages.h"
#include "model/robot_model.h"
#include "sim/faults.h"
#include "sim/world.h"

namespace sag::app {

class ClosedLoop {
 public:
  // world, model and robot must outlive the loop; model is the controller's (it follows the estimate).
  ClosedLoop(const FaultSetup& faults, sim::World& world, RobotModel& model, RobotStages& robot)
      : world_(world), model_(model), robot_(robot), state_faults_(faults.state), actuator_faults_(faults.actuator) {}

  // The start of a tick: the world's sensors (the truth) and, through the state faults, the estimate.
  const sim::Measurements& measure() {
    meas_ = world_.measure();
    est_ = state_faults_.active() ? &state_faults_.estimate(meas_.state) : &meas_.state;
    return meas_;
  }
  const RobotState& truth() const { return meas_.state; }
  const RobotState& estimate() const { return *est_; }
  bool estimated() const { return state_faults_.active(); }  // false: the controllers get the truth

  // The robot's computer on this tick's estimate and frame (nullptr: none delivered), its command through the
  // actuator faults to the world. Returns the number of joints whose torque the world clamped to its limit.
  int control(const sim::CameraFrame* frame) {
    model_.update(*est_);
    const ActuatorVector& tau = robot_.tick(model_, *est_, frame, world_.timestep());
    return world_.setCommand(actuator_faults_.active() ? actuator_faults_.apply(meas_.state.time_s, tau) : tau);
  }

 private:
  sim::World& world_;
  RobotModel& model_;
  RobotStages& robot_;
  sim::StateFaults state_faults_;
  sim::ActuatorFaults actuator_faults_;
  sim::Measurements meas_;
  const RobotState* est_ = &meas_.state;
};

}  // namespace sag::app
