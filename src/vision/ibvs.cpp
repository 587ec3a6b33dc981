#include "vision/ibvs.h"

#include <algorithm>
#include <cmath>

namespace sag::vision {

Ibvs::Ibvs(const IbvsParams& p) : p_(p) {}

void Ibvs::reset(const Eigen::Vector3d& q_wr_now) {
  q_ = q_wr_now;
  qd_.setZero();
  xi_c_.setZero();
  e_.setZero();
  L_.setZero();
  saturated_ = false;
  status_ = IbvsStatus::Idle;
  last_detection_s_ = -std::numeric_limits<double>::infinity();
}

void Ibvs::hold(IbvsStatus s) {
  qd_.setZero();
  xi_c_.setZero();
  saturated_ = false;
  status_ = s;
}

void Ibvs::onDetection(const Detection& d, const CameraIntrinsics& K, const RobotModel& model,
                       const Eigen::Vector3d& target_rate, double lead_s) {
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

  // Wrist block of the camera Jacobian (world frame, linear velocity of the camera origin).
  const Eigen::Matrix<double, 6, kNumWristJoints> J_wr = model.cameraJacobian().middleCols<kNumWristJoints>(kWristDof);

  // Feature-space target rate: -lambda e_s, minus (optionally) the rate the other joints already cause.
  Eigen::Vector3d sdot_des = -p_.lambda * e_;
  if (feed_forward) sdot_des -= target_rate;
  if (p_.compensate_ego_motion) {
    Vector6d tw_world = model.cameraJacobian() * model.u();
    tw_world.noalias() -= J_wr * model.u().segment<kNumWristJoints>(kWristDof);
    Vector6d tw_cam;
    tw_cam.head<3>().noalias() = R_c.transpose() * tw_world.head<3>();
    tw_cam.tail<3>().noalias() = R_c.transpose() * tw_world.tail<3>();
    sdot_des.noalias() -= L_ * tw_cam;
  }

  Eigen::Vector3d qd;
  if (p_.law == IbvsParams::Law::Paper) {
    // Sec. III-B: xi_c^d = -lambda L^+ e_s, then qd_wr^d = J_wr^+ [R 0; 0 R] xi_c^d (eq. 10).
    xi_c_.noalias() = dampedPinv<3, 6>(L_, p_.damping) * sdot_des;
    Vector6d xi_world;
    xi_world.head<3>().noalias() = R_c * xi_c_.head<3>();
    xi_world.tail<3>().noalias() = R_c * xi_c_.tail<3>();
    qd.noalias() = dampedPinv<6, kNumWristJoints>(J_wr, p_.damping) * xi_world;
  } else {
    // Joint space: s_dot = L V J_wr qd_wr, V = blockdiag(R_c^T, R_c^T) (world -> optical).
    Eigen::Matrix<double, 6, kNumWristJoints> VJ;
    VJ.topRows<3>().noalias() = R_c.transpose() * J_wr.topRows<3>();
    VJ.bottomRows<3>().noalias() = R_c.transpose() * J_wr.bottomRows<3>();
    const Eigen::Matrix3d A = L_ * VJ;
    qd.noalias() = dampedPinv<3, 3>(A, p_.damping) * sdot_des;
    xi_c_.noalias() = VJ * qd;
  }

  // Velocity bound: scale the whole vector, keeping its direction.
  const double m = qd.cwiseAbs().maxCoeff();
  saturated_ = m > p_.max_qd;
  if (saturated_) {
    qd *= p_.max_qd / m;
    xi_c_ *= p_.max_qd / m;
  }
  if (!qd.allFinite()) {
    hold(IbvsStatus::NoTarget);
    return;
  }
  qd_ = qd;
  status_ = IbvsStatus::Tracking;
}

void Ibvs::update(double t, double dt, arm::ArmReference& ref) {
  if (lost(t)) qd_.setZero();
  q_ += qd_ * dt;  // eq. 10
  for (int i = 0; i < kNumWristJoints; ++i) {
    if (q_[i] >= p_.q_max[i]) {
      q_[i] = p_.q_max[i];
      qd_[i] = std::min(qd_[i], 0.0);
    } else if (q_[i] <= p_.q_min[i]) {
      q_[i] = p_.q_min[i];
      qd_[i] = std::max(qd_[i], 0.0);
    }
  }
  ref.q_wr = q_;
  ref.qd_wr = qd_;
}

}  // namespace sag::vision
