// Foot contact without a foot sensor (HyQReal has none): each leg's ground-reaction force estimated from the
// torques its motors applied, through the leg's Jacobian and the model's gravity and Coriolis terms, as the
// legged-state-estimation literature does (Bloesch et al. 2012; Camurri et al. 2017, "Probabilistic contact
// estimation", HyQ). The leg rows of eq. 1, with the leg's own acceleration from its encoders' velocities (one
// tick's difference) and the base's acceleration neglected:
//   M_ll qdd_l + h_l = tau_l + J_l^T f_l   =>   f_l = J_l^-T (M_ll qdd_l + h_l - tau_l)
// (J_l: the foot's 3x3 Jacobian w.r.t. the leg's joints). The inertial term is what makes a touchdown seen at once:
// the impact stops the leg before its torques change.
// The gait's prior (contact_prior.h) and the force's evidence are fused as log-odds: a logistic likelihood of
// width force_scale_n around the thresholds, so that the prior p moves them by force_scale_n ln(p / (1 - p))
// (p = 0.9: 13 N down; 0.1: 13 N up; 0.5: none). A foot is in contact while the normal (world z) part of f_l,
// so moved, is above on_n, and until it drops below off_n.
// Allocation-free; runs in the 1 kHz tick.
#pragma once

#include <array>

#include <Eigen/Dense>

#include "robot/estimation/contact_prior.h"
#include "robot/model/robot_model.h"

namespace sag::estimation {

struct ContactParams {
  // HyQReal's 140 kg puts ~340 N on each foot standing, ~780 N on each stance foot of a trot. A swinging foot
  // reads at most ~20 N (trot-in-place; ~40 N without the inertial term), a touchdown 50-95 N in its first tens of
  // milliseconds.
  double on_n = 50;   // contact from this estimated normal force [N]
  double off_n = 25;  // until it drops below this [N]
  double force_scale_n = 6;  // the force likelihood's logistic width [N]: the touchdown's rise is ~10 N per tick
  ContactPriorParams prior;
};

class ContactEstimator {
 public:
  explicit ContactEstimator(const ContactParams& p = {}) : p_(p) {}
  // (model updated with this tick's state, the joint velocities, the torques the motors applied at the last
  // step, the tick's period, the gait's prior) => each foot's ground-reaction force and contact.
  void update(const RobotModel& model, const JointVector& qd, const ActuatorVector& tau_measured, double dt,
              const ContactPrior& prior);
  bool contact(int leg) const { return contact_[leg]; }
  const Eigen::Vector3d& force(int leg) const { return f_[leg]; }  // on the foot, world [N]
  const std::array<bool, kNumLegs>& contacts() const { return contact_; }

 private:
  ContactParams p_;
  std::array<bool, kNumLegs> contact_{};
  std::array<Eigen::Vector3d, kNumLegs> f_{};
  JointVector qd_prev_ = JointVector::Zero();
  bool first_ = true;
};

}  // namespace sag::estimation
