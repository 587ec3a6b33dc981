#include "robot/arm/wrist_control.h"

#include "common/math.h"

namespace sag::arm {

void wristCartesianImpedance(const RobotModel& model, const WristCartesianParams& p, const ArmReference& ref,
                             ActuatorVector& tau, Eigen::Vector3d* ee_err_hf) {
  const Eigen::Matrix3d& R_hf = model.horizontalRotation();
  const Jacobian6& Je = model.eeJacobian();
  Jacobian3 Jp_hf;
  model.horizontalJacobian(model.eePosition(), Je.topRows<3>(), Jp_hf);
  const Eigen::Vector3d x = model.toHorizontal(model.eePosition());
  const Eigen::Vector3d xd = Jp_hf * model.u();
  const Eigen::Vector3d e = ref.ee_pos_hf - x;
  const Eigen::Vector3d f = p.kpc.cwiseProduct(e) + p.kdc.cwiseProduct(ref.ee_vel_hf - xd);
  // Roll about the tool axis only (HF).
  const Eigen::Matrix3d R_ee_hf = R_hf.transpose() * model.eeRotation();
  const Eigen::Vector3d z_tool = R_ee_hf.col(2);
  const Eigen::Vector3d e_rot = rotationError(ref.ee_rot_hf, R_ee_hf);
  const Eigen::Vector3d w_hf = R_hf.transpose() * (Je.bottomRows<3>() * model.u());
  const Eigen::Vector3d m = (p.k_roll * e_rot.dot(z_tool) - p.d_roll * w_hf.dot(z_tool)) * z_tool;
  // Eq. 7 with J_wr = last three columns of J_{e,a}, in the HF.
  const Eigen::Matrix<double, 3, 3> Jwr_p = Jp_hf.middleCols<kNumWristJoints>(kWristDof);
  const Eigen::Matrix<double, 3, 3> Jwr_r = R_hf.transpose() * Je.bottomRows<3>().middleCols<kNumWristJoints>(kWristDof);
  tau.segment<kNumWristJoints>(kArmJoint + kNumShelbowJoints) =
      Jwr_p.transpose() * f + Jwr_r.transpose() * m + model.h().segment<kNumWristJoints>(kWristDof);
  if (ee_err_hf) *ee_err_hf = e;
}

void wristJointImpedance(const RobotModel& model, const RobotState& s, const WristJointParams& p,
                         const ArmReference& ref, ActuatorVector& tau) {
  constexpr int j0 = kArmJoint + kNumShelbowJoints;
  const Eigen::Vector3d q = s.q.segment<kNumWristJoints>(j0), qd = s.qd.segment<kNumWristJoints>(j0);
  // Eq. 8.
  tau.segment<kNumWristJoints>(j0) = p.kpj.cwiseProduct(ref.q_wr - q) + p.kdj.cwiseProduct(ref.qd_wr - qd) +
                                     model.h().segment<kNumWristJoints>(kWristDof);
}

}  // namespace sag::arm
