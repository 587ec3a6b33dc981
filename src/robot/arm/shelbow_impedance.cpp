#include "robot/arm/shelbow_impedance.h"

namespace sag::arm {

void shelbowImpedance(const RobotModel& model, const RobotState& s, const ShelbowParams& p,
                      const ArmReference& ref, ActuatorVector& tau, ShelbowState* out) {
  Jacobian3 J_hf;
  model.horizontalJacobian(model.wristPosition(), model.wristJacobian(), J_hf);
  const Eigen::Vector3d x = model.toHorizontal(model.wristPosition());
  const Eigen::Vector3d xd = J_hf * model.u();
  // Eq. 6.
  const Eigen::Vector3d f = p.kp.cwiseProduct(ref.wrist_pos_hf - x) + p.kd.cwiseProduct(ref.wrist_vel_hf - xd);
  const Eigen::Matrix<double, 3, 4> J_sh = J_hf.middleCols<kNumShelbowJoints>(kArmDof);
  Eigen::Matrix<double, 4, 1> t = J_sh.transpose() * f + model.h().segment<kNumShelbowJoints>(kArmDof);
  // Null-space posture: N = I - J^T (J^T)^+ projects onto torques that do no work on the wrist point.
  const Eigen::Matrix<double, 3, 4> Jt_pinv = dampedPinv<4, 3>(J_sh.transpose(), p.damping);
  const Eigen::Matrix4d N = Eigen::Matrix4d::Identity() - J_sh.transpose() * Jt_pinv;
  const auto q = s.q.segment<kNumShelbowJoints>(kArmJoint);
  const auto qd = s.qd.segment<kNumShelbowJoints>(kArmJoint);
  t += N * (p.null_kp * (p.q_null - q) - p.null_kd * qd);
  tau.segment<kNumShelbowJoints>(kArmJoint) = t;
  if (out) {
    out->x_hf = x;
    out->xd_hf = xd;
    out->force_hf = f;
  }
}

}  // namespace sag::arm
