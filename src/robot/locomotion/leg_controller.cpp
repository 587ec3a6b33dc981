#include "robot/locomotion/leg_controller.h"

namespace sag::locomotion {

void LegController::update(const RobotModel& model, const GaitState& gait, const GroundForces& forces,
                           const SwingTargets& swing, const BaseReference& ref, ActuatorVector& tau) {
  const VectorU& u = model.u();
  const VectorU& h = model.h();
  // Desired base twist in the u convention (world linear, world angular).
  Eigen::Matrix<double, 6, 1> u_b_des;
  u_b_des << ref.vel, ref.angvel;
  for (int l = 0; l < kNumLegs; ++l) {
    const int dof = kLegDof + 3 * l;
    const Jacobian3& J = model.footJacobian(l);
    const Eigen::Matrix3d J_l = J.middleCols<3>(dof);
    const Eigen::Vector3d qd = u.segment<3>(dof);
    Eigen::Vector3d t = h.segment<3>(dof);
    if (gait.isStance(l)) {
      t -= J_l.transpose() * forces.F[l];  // eq. 5 feed-forward
      // Foot still in the world while the base moves as desired: J_b u_b_des + J_l qd_des = 0.
      const Eigen::Vector3d v_foot_from_base = J.leftCols<6>() * u_b_des;
      const Eigen::Vector3d qd_des = J_l.partialPivLu().solve(-v_foot_from_base);
      t += p_.stance_kd * (qd_des - qd);
      if (gait.load[l] < 1.0) {
        t += (1.0 - gait.load[l]) * swing_tau_[l];
      } else {
        swing_tau_[l].setZero();
      }
    } else {
      const Eigen::Vector3d v = J * u;
      const SwingPoint& s = swing.point[l];
      const Eigen::Vector3d f = p_.swing_kp.cwiseProduct(s.p - model.footPosition(l)) +
                                p_.swing_kd.cwiseProduct(s.v - v);
      swing_tau_[l] = J_l.transpose() * f;
      t += swing_tau_[l];
    }
    tau.segment<3>(kLegJoint + 3 * l) = t;
  }
}

}  // namespace sag::locomotion
