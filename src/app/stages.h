// RobotStages: the robot's computer, wired: one tick reads top to bottom,
//   perception (a delivered frame) => behaviour => whole-body controller (with its supervisor).
// The runner, the tests and the benchmarks all tick the robot through this.
#pragma once

#include <memory>

#include "app/scenario.h"
#include "app/tick_record.h"
#include "behavior/behaviour.h"
#include "behavior/teleop.h"
#include "common/events.h"
#include "control/whole_body_controller.h"
#include "sim/camera_sensor.h"
#include "vision/perception.h"

namespace sag::app {

class RobotStages {
 public:
  // Throws InputError for a bad behaviour (e.g. a tree file). `model` is the controller's model.
  RobotStages(const Scenario& s, const RobotModel& model);
  // (model updated with st, state, the frame delivered at this tick or nullptr) => actuator commands.
  const ActuatorVector& tick(const RobotModel& model, const RobotState& st, const sim::CameraFrame* frame,
                             double dt);
  // The stages' part of the tick's record: perception, references, phase ("teleop" while it drives),
  // controller output.
  void record(TickRecord& r) const;
  // A person's base commands (the viewer): while t->active, the behaviour is not ticked and the controller
  // follows t's base command and trot, the arm held at home (behavior/teleop.h). nullptr (the default): the
  // behaviour alone. t must outlive its use; it is read at every tick.
  void setTeleop(const behavior::Teleop* t) { teleop_ = t; }
  bool teleopActive() const { return teleop_ && teleop_->active; }

  EventQueue& events() { return events_; }
  const vision::Perception& perception() const { return *perception_; }
  const behavior::Behaviour& behaviour() const { return *behaviour_; }
  const control::WholeBodyController& wbc() const { return *wbc_; }

 private:
  // Events of the frame timing (camera_frame_late, camera_frames_missing) and of the target selection
  // (target_rejected: wrong size, outside the gate, ambiguous).
  void reportFrameTiming(double t, bool frame);
  void reportSelection(double t, const vision::PerceptionOut& p);

  EventQueue events_;
  bool frame_late_ = false;
  vision::TargetSelection last_selection_ = vision::TargetSelection::None;
  std::unique_ptr<vision::Perception> perception_;
  std::unique_ptr<behavior::Behaviour> behaviour_;
  std::unique_ptr<control::WholeBodyController> wbc_;
  const behavior::References* refs_ = nullptr;
  const behavior::Teleop* teleop_ = nullptr;
  behavior::References teleop_refs_;  // the arm at home, no servo; base and trot from teleop_
};

}  // namespace sag::app
