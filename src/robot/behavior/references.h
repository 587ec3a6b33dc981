// References: what the Behaviour stage asks of the whole-body controller at one tick (plain data).
#pragma once

#include "robot/arm/arm_types.h"
#include "robot/locomotion/base_planner.h"

namespace sag::behavior {

struct References {
  locomotion::BaseCommand base;  // velocity, heading rate, height and pitch, horizontal frame
  bool trot = false;             // the walking trot is on (the controller starts/stops the gait on a change)
  arm::ArmReference arm;         // Shelbow wrist point (eq. 6), wrist mode and its reference (eq. 7/8), gripper
  bool visual_servo = false;     // the wrist follows the IBVS references (eq. 9-10) instead of arm.q_wr
};

}  // namespace sag::behavior
