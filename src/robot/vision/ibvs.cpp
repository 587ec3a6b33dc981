#include "robot/vision/ibvs.h"

#include <algorithm>
#include <cmath>

namespace sag::vision {

Ibvs::Ibvs(const IbvsParams& p) : p_(p), frames_(p.frames) {}

void Ibvs::reset(const Eigen::Vector3d& q_wr_now) {
  ArmJointVector q = ArmJointVector::Zero();
  q.tail<kNumWristJoints>() = q_wr_now;
  resetArm(q);
}

void Ibvs::resetArm(const ArmJointVector& q_arm_now) {
  q_ = q_arm_now;
  if (p_.joints == IbvsParams::Joints::Wrist) q_.head<kNumShelbowJoints>().setZero();
  qd_.setZero();
  xi_c_.setZero();
  e_.setZero();
  L_.setZero();
  saturated_ = false;
  status_ = IbvsStatus::Idle;
  last_detection_s_ = -std::numeric_limits<double>::infinity();
  frames_.reset();
  hold_scale_ = 1.0;
}

void Ibvs::pinDesired(const ArmJointVector& q_arm) {
  q_ = q_arm;
  if (p_.joints == IbvsParams::Joints::Wrist) q_.head<kNumShelbowJoints>().setZero();
  qd_.setZero();
}

void Ibvs::hold(IbvsStatus s) {
  qd_.setZero();
  xi_c_.setZero();
  saturated_ = false;
  status_ = s;
}

void Ibvs::onDetection(const Detection& d, const CameraIntrinsics& K, const RobotModel& model,
                       const Eigen::Vector3d& target_rate, double lead_s) {
  frames_.onFrame(d.stamp_s + lead_s);  // a frame, with or without the object
  if (!d.valid || !d.hasDepth() || !d.center_px.allFinite()) {
    hold(IbvsStatus::NoTarget);
    return;
  }
  const Eigen::Matrix3d& R_c = model.cameraRotation();  // world <- optical
  const Eigen::Matrix3d R_cb = model.baseRotation().transpose() * R_c;  // base <- optical
  const double Z = d.depth_m;
  e_ = features(d, K, R_cb);
  const bool feed_forward = target_rate.allFinite() && target_rate.squaredNorm() > 0;
  if (feed_forward) e_.head<2>() += lead_s * target_rate.head<2>();  // where the target is now
  L_ = interactionMatrix(e_.x(), e_.y(), Z, R_cb);
  last_detection_s_ = d.stamp_s;
  if (Z < p_.min_depth_m) {
    hold(IbvsStatus::TooClose);
    return;
  }

  // Feature-space target rate: -lambda e_s, minus (optionally) the target's own image motion.
  Eigen::Vector3d sdot_des = -p_.lambda * e_;
  if (feed_forward) sdot_des -= target_rate;

  bool ok;
  if (p_.joints == IbvsParams::Joints::Wrist) {
    // Wrist block of the camera Jacobian (world frame, linear velocity of the camera origin).
    const Eigen::Matrix<double, 6, kNumWristJoints> J_wr = model.cameraJacobian().middleCols<kNumWristJoints>(kWristDof);
    Eigen::Vector3d qd;
    ok = solve<kNumWristJoints>(J_wr, model, sdot_des, qd);
    qd_.head<kNumShelbowJoints>().setZero();
    qd_.tail<kNumWristJoints>() = qd;
  } else {
    // The seven arm columns J_a: the full-arm servo.
    const Eigen::Matrix<double, 6, kNumArmJoints> J_a = model.cameraJacobian().middleCols<kNumArmJoints>(kArmDof);
    ok = solve<kNumArmJoints>(J_a, model, sdot_des, qd_);
  }
  if (!ok) {
    hold(IbvsStatus::NoTarget);
    return;
  }
  status_ = IbvsStatus::Tracking;
}

template <int N>
bool Ibvs::solve(const Eigen::Matrix<double, 6, N>& J, const RobotModel& model, const Eigen::Vector3d& sdot_des_in,
                 Eigen::Matrix<double, N, 1>& qd_out) {
  using VectorN = Eigen::Matrix<double, N, 1>;
  const Eigen::Matrix3d& R_c = model.cameraRotation();  // world <- optical
  Eigen::Vector3d sdot_des = sdot_des_in;
  if (p_.compensate_ego_motion) {
    // The camera twist of every joint the servo does not drive (base, legs and, for the wrist, the Shelbow).
    Vector6d tw_world = model.cameraJacobian() * model.u();
    const int first = N == kNumWristJoints ? kWristDof : kArmDof;
    tw_world.noalias() -= J * model.u().template segment<N>(first);
    Vector6d tw_cam;
    tw_cam.head<3>().noalias() = R_c.transpose() * tw_world.head<3>();
    tw_cam.tail<3>().noalias() = R_c.transpose() * tw_world.tail<3>();
    sdot_des.noalias() -= L_ * tw_cam;
  }

  VectorN qd;
  if (p_.law == IbvsParams::Law::Paper) {
    // Sec. III-B: xi_c^d = -lambda L^+ e_s, then qd^d = J^+ [R 0; 0 R] xi_c^d (eq. 10).
    xi_c_.noalias() = dampedPinv<3, 6>(L_, p_.damping) * sdot_des;
    Vector6d xi_world;
    xi_world.head<3>().noalias() = R_c * xi_c_.head<3>();
    xi_world.tail<3>().noalias() = R_c * xi_c_.tail<3>();
    qd.noalias() = dampedPinv<6, N>(J, p_.damping) * xi_world;
  } else {
    // Joint space: s_dot = L V J qd, V = blockdiag(R_c^T, R_c^T) (world -> optical).
    Eigen::Matrix<double, 6, N> VJ;
    VJ.template topRows<3>().noalias() = R_c.transpose() * J.template topRows<3>();
    VJ.template bottomRows<3>().noalias() = R_c.transpose() * J.template bottomRows<3>();
    const Eigen::Matrix<double, 3, N> A = L_ * VJ;
    qd.noalias() = dampedPinv<3, N>(A, p_.damping) * sdot_des;
    xi_c_.noalias() = VJ * qd;
  }

  // Velocity bound: scale the whole vector, keeping its direction.
  const double m = qd.cwiseAbs().maxCoeff();
  saturated_ = m > p_.max_qd;
  if (saturated_) {
    qd *= p_.max_qd / m;
    xi_c_ *= p_.max_qd / m;
  }
  if (!qd.allFinite()) return false;
  qd_out = qd;
  return true;
}

void Ibvs::update(double t, double dt, arm::ArmReference& ref) {
  if (lost(t)) qd_.setZero();
  // Missing frames: the last frame's rate, held, then decayed (s = 1 exactly while held: no change at all).
  hold_scale_ = frames_.holdScale(t);
  ArmJointVector qd = qd_ * hold_scale_;
  q_ += qd * dt;  // eq. 10
  const bool arm = p_.joints == IbvsParams::Joints::Arm;
  for (int i = arm ? 0 : kNumShelbowJoints; i < kNumArmJoints; ++i) {
    const double hi = arm ? p_.arm_q_max[i] : p_.q_max[i - kNumShelbowJoints];
    const double lo = arm ? p_.arm_q_min[i] : p_.q_min[i - kNumShelbowJoints];
    if (q_[i] >= hi) {
      q_[i] = hi;
      qd_[i] = std::min(qd_[i], 0.0);
      qd[i] = std::min(qd[i], 0.0);
    } else if (q_[i] <= lo) {
      q_[i] = lo;
      qd_[i] = std::max(qd_[i], 0.0);
      qd[i] = std::max(qd[i], 0.0);
    }
  }
  ref.q_wr = q_.tail<kNumWristJoints>();
  ref.qd_wr = qd.tail<kNumWristJoints>();
  ref.full_arm = arm;
  if (arm) {
    ref.q_arm = q_;
    ref.qd_arm = qd;
  }
}

}  // namespace sag::vision
