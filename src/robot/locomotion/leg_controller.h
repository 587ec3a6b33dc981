// LegController (paper, eq. 5): tau_l = tau_ff + PD.
// Stance legs: tau = h_l - J_st,l^T F_g (the ground reaction forces of the trunk QP, plus the leg's own
// gravity/Coriolis h_l) + a joint damper towards the joint velocities that keep the foot still while the
// base moves as desired. Swing legs: a Cartesian PD on the swing trajectory mapped through J^T, plus h_l.
#pragma once

#include <array>

#include <Eigen/Dense>

#include "robot/locomotion/gait.h"
#include "robot/locomotion/swing.h"
#include "robot/locomotion/trunk_controller.h"
#include "robot/model/robot_model.h"

namespace sag::locomotion {

struct LegParams {
  Eigen::Vector3d swing_kp{2500, 2500, 2500};  // [N/m], world axes
  Eigen::Vector3d swing_kd{80, 80, 80};        // [N s/m]
  double stance_kd = 5.0;                      // [N m s/rad]
};

struct SwingTargets {
  std::array<SwingPoint, kNumLegs> point;  // desired foot position/velocity of swing legs, world
};

class LegController {
 public:
  explicit LegController(const LegParams& p) : p_(p) {
    for (auto& t : swing_tau_) t.setZero();
  }
  // (model, gait, ground forces, swing targets, base reference) => (12 leg torques into tau, eq. 5).
  // Allocation-free.
  void update(const RobotModel& model, const GaitState& gait, const GroundForces& forces,
              const SwingTargets& swing, const BaseReference& ref, ActuatorVector& tau);
  const LegParams& params() const { return p_; }

 private:
  LegParams p_;
  // Last swing PD torque of each leg: faded out while the foot's load ramps in after touchdown, so that
  // switching from position to force control does not make the torque jump.
  std::array<Eigen::Vector3d, kNumLegs> swing_tau_{};
};

}  // namespace sag::locomotion
