// ScriptBehaviour: a scenario's time-triggered script as a Behaviour (the scenarios of the building blocks:
// stand, trot, walk, turn, push, arm-*, visual-servo-*). The same stage as the SAG tree, so every scenario
// runs through perception => behaviour => whole-body controller.
#pragma once

#include "robot/behavior/behaviour.h"
#include "common/math.h"
#include "common/events.h"

namespace sag::behavior {

enum class ArmTask { Hold, Circle };

struct ScriptParams {
  double gait_start_s = -1, gait_stop_s = -1;  // trot on/off times (-1: never) [s]
  double command_start_s = 1.5;                // base velocity commands apply from here [s]
  locomotion::BaseCommand command;             // velocities, height and pitch
  double yaw_delta_rad = 0;                    // turn task: change the heading by this much (0: off)
  double max_yaw_rate = 0.8;                   // the turn task's rate bound when command.yaw_rate is 0 [rad/s]
  ArmTask arm_task = ArmTask::Hold;
  double circle_radius_m = 0.05, circle_period_s = 4.0;
  arm::WristMode wrist_mode = arm::WristMode::Joint;
  bool gripper_close = false;
  bool visual_servo = false;                   // the wrist follows the IBVS from visual_servo_start_s
  double visual_servo_start_s = 0.5;
};

class ScriptBehaviour : public Behaviour {
 public:
  // home: the arm reference the script starts from (arm::homeReference of the initial posture).
  ScriptBehaviour(const ScriptParams& p, const arm::ArmReference& home, EventQueue& events);
  // (heading, t) => (gait, base command, arm task, visual servo on/off)
  const References& tick(const RobotModel& model, const RobotState& st, const vision::PerceptionOut& p,
                         double t) override;
  const char* phase() const override { return "script"; }

 private:
  void armTask(double t);
  ScriptParams p_;
  arm::ArmReference home_;
  EventQueue& events_;
  References ref_;
  double yaw_start_ = 0;
  AngleUnwrapper yaw_;
  bool yaw_init_ = false, trot_reported_ = false, stop_reported_ = false;
};

}  // namespace sag::behavior
