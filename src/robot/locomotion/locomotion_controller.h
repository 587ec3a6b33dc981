// LocomotionController: one 1 kHz locomotion tick, composed of the paper's components:
// BasePlanner (commands -> desired base motion) -> GaitScheduler (trot) -> footholds and swing trajectories
// -> TrunkController (wrench PD + QP, eq. 2-4) -> LegController (eq. 5). Writes the leg torques; the arm's
// are the ArmController's (zero here). Safety (falls, non-finite values) is the whole-body controller's
// robot-level supervisor (control/supervisor.h). Allocation-free after construction.
#pragma once

#include <array>

#include "robot/locomotion/base_planner.h"
#include "robot/locomotion/gait.h"
#include "robot/locomotion/leg_controller.h"
#include "robot/locomotion/swing.h"
#include "robot/locomotion/trunk_controller.h"

namespace sag::locomotion {

struct LocomotionParams {
  GaitParams gait;
  SwingParams swing;
  FootholdParams foothold;
  TrunkParams trunk;
  LegParams legs;
  BaseLimits limits;
  std::array<Eigen::Vector2d, kNumLegs> nominal_feet_hf;  // foot places under the hips, horizontal frame [m]
  double initial_height_m = 0.49;
};

// Nominal foot places: the feet of `q_home` in the trunk frame (x, y), as the horizontal frame sees them.
std::array<Eigen::Vector2d, kNumLegs> nominalFeet(const RobotModel& model, const JointVector& q_home);

struct LocomotionTelemetry {
  GroundForces forces;
  BaseReference ref;
  std::array<Eigen::Vector3d, kNumLegs> foothold;
  SwingTargets swing;
};

class LocomotionController {
 public:
  explicit LocomotionController(const LocomotionParams& p);
  void startGait() { gait_.start(); }
  void stopGait() { gait_.requestStop(); }
  // (model, state, base command) => (leg torques; arm and gripper entries zero). Allocation-free.
  ActuatorVector update(const RobotModel& model, const RobotState& s, const BaseCommand& cmd, double dt);

  const GaitState& gait() const { return gait_.state(); }
  long clampedCommands() const { return clamped_commands_; }  // ticks whose base command was out of range
  const BasePlanner& planner() const { return planner_; }
  const LocomotionTelemetry& telemetry() const { return tel_; }
  const TrunkController& trunk() const { return trunk_; }
  const LocomotionParams& params() const { return p_; }

 private:
  LocomotionParams p_;
  BasePlanner planner_;
  GaitScheduler gait_;
  TrunkController trunk_;
  LegController legs_;
  long clamped_commands_ = 0;
  LocomotionTelemetry tel_;
  std::array<Eigen::Vector3d, kNumLegs> liftoff_;
  std::array<double, kNumLegs> late_t_{};
  bool initialised_ = false;
};

}  // namespace sag::locomotion
