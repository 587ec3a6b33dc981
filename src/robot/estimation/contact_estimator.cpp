#include "robot/estimation/contact_estimator.h"

#include <algorithm>
#include <cmath>

namespace sag::estimation {

void ContactEstimator::update(const RobotModel& model, const JointVector& qd, const ActuatorVector& tau_measured,
                              double dt, const ContactPrior& prior) {
  const VectorU& h = model.h();
  const bool rates = !first_ && dt > 0 && qd.allFinite() && qd_prev_.allFinite();
  for (int l = 0; l < kNumLegs; ++l) {
    const int dof = kLegDof + 3 * l, joint = kLegJoint + 3 * l;
    const Eigen::Matrix3d J = model.footJacobian(l).middleCols<3>(dof);  // world, w.r.t. the leg's joints
    const Eigen::Vector3d qdd =
        rates ? Eigen::Vector3d((qd.segment<3>(joint) - qd_prev_.segment<3>(joint)) / dt) : Eigen::Vector3d::Zero();
    const Eigen::Vector3d rhs =
        model.M().block<3, 3>(dof, dof) * qdd + h.segment<3>(dof) - tau_measured.segment<3>(joint);
    // J^T f = rhs; a leg stretched to a singularity gives no estimate (no contact said).
    Eigen::FullPivLU<Eigen::Matrix3d> lu(J.transpose());
    f_[l] = lu.rank() == 3 ? Eigen::Vector3d(lu.solve(rhs)) : Eigen::Vector3d::Zero();
    if (!f_[l].allFinite()) f_[l].setZero();
    const double p = std::clamp(prior[l], 1e-6, 1.0 - 1e-6);
    const double fz = f_[l].z() + p_.force_scale_n * std::log(p / (1.0 - p));
    contact_[l] = contact_[l] ? fz > p_.off_n : fz > p_.on_n;
  }
  qd_prev_ = qd;
  first_ = false;
}

}  // namespace sag::estimation
