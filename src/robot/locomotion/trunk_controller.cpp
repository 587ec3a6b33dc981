#include "robot/locomotion/trunk_controller.h"

#include <cmath>

#include "common/math.h"

namespace sag::locomotion {

namespace {
constexpr int kRowsPerFoot = 5;  // four pyramid faces + normal-force bounds
constexpr double kInf = std::numeric_limits<double>::infinity();
}  // namespace

TrunkController::TrunkController(const TrunkParams& p)
    : p_(p),
      qp_(3 * kNumLegs, kRowsPerFoot * kNumLegs),
      A_(6, 3 * kNumLegs),
      AtQ_(3 * kNumLegs, 6),
      H_(3 * kNumLegs, 3 * kNumLegs),
      C_(kRowsPerFoot * kNumLegs, 3 * kNumLegs),
      g_(3 * kNumLegs),
      lb_(kRowsPerFoot * kNumLegs),
      ub_(kRowsPerFoot * kNumLegs),
      x_(3 * kNumLegs) {
  for (auto& f : out_.F) f.setZero();
}

const GroundForces& TrunkController::update(const RobotModel& model, const BaseReference& ref,
                                            const GaitState& gait) {
  // Eq. 3-4: PD on the base pose; the rotational gains act along the horizontal-frame axes.
  const Eigen::Vector3d& p_b = model.basePosition();
  const VectorU& u = model.u();
  Eigen::Vector3d e_p = ref.pos - p_b;
  const Eigen::Matrix3d& R_hf = model.horizontalRotation();
  Eigen::Vector3d e_p_hf = R_hf.transpose() * e_p;
  for (int i = 0; i < 2; ++i) {
    e_p_hf[i] = std::clamp(e_p_hf[i], -p_.max_position_error_m, p_.max_position_error_m);
  }
  const Eigen::Vector3d e_v_hf = R_hf.transpose() * (ref.vel - u.segment<3>(0));
  const Eigen::Vector3d F_pd = R_hf * (p_.kp_lin.cwiseProduct(e_p_hf) + p_.kd_lin.cwiseProduct(e_v_hf));
  const Eigen::Vector3d e_r_hf = R_hf.transpose() * rotationError(ref.rot, model.baseRotation());
  const Eigen::Vector3d e_w_hf = R_hf.transpose() * (ref.angvel - model.baseAngularVelocity());
  const Eigen::Vector3d T_pd = R_hf * (p_.kp_ang.cwiseProduct(e_r_hf) + p_.kd_ang.cwiseProduct(e_w_hf));
  // Full-model compensation: gravity of the whole robot and the velocity coupling of legs and arm (h_b).
  out_.wrench_des.head<3>() = F_pd + model.h().segment<3>(0);
  out_.wrench_des.tail<3>() = T_pd + model.h().segment<3>(3);

  // Stance feet only.
  int n = 0, mask = 0;
  std::array<int, kNumLegs> col{};
  for (int l = 0; l < kNumLegs; ++l) {
    col[l] = -1;
    if (!gait.isStance(l)) continue;
    col[l] = n;
    mask |= 1 << l;
    const Eigen::Vector3d r = model.footPosition(l) - p_b;
    A_.block<3, 3>(0, 3 * n).setIdentity();
    A_.block<3, 3>(3, 3 * n) = skew(r);
    ++n;
  }
  out_.stance_count = n;
  for (auto& f : out_.F) f.setZero();
  if (n == 0) {
    out_.status = QpStatus::Optimal;
    out_.wrench_out.setZero();
    return out_;
  }
  const int nv = 3 * n, m = kRowsPerFoot * n;
  auto A = A_.leftCols(nv);
  auto H = H_.topLeftCorner(nv, nv);
  auto AtQ = AtQ_.topRows(nv);
  AtQ.noalias() = A.transpose() * p_.Q.asDiagonal();  // in two steps: the triple product would allocate
  H.noalias() = 2.0 * AtQ * A;
  H.diagonal().array() += 2.0 * p_.R;
  g_.head(nv).noalias() = -2.0 * AtQ * out_.wrench_des;

  // Inscribed friction pyramid |f_x|, |f_y| <= mu/sqrt(2) f_z stays inside the true (elliptic) cone.
  const double mu = p_.mu / std::sqrt(2.0);
  auto C = C_.topLeftCorner(m, nv);
  C.setZero();
  for (int l = 0; l < kNumLegs; ++l) {
    if (col[l] < 0) continue;
    const int c = 3 * col[l], r = kRowsPerFoot * col[l];
    C(r + 0, c + 0) = 1;  C(r + 0, c + 2) = -mu;
    C(r + 1, c + 0) = -1; C(r + 1, c + 2) = -mu;
    C(r + 2, c + 1) = 1;  C(r + 2, c + 2) = -mu;
    C(r + 3, c + 1) = -1; C(r + 3, c + 2) = -mu;
    C(r + 4, c + 2) = 1;
    for (int k = 0; k < 4; ++k) {
      lb_[r + k] = -kInf;
      ub_[r + k] = 0.0;
    }
    const double load = gait.load[l];
    lb_[r + 4] = p_.f_min * load;
    ub_[r + 4] = std::max(p_.f_max * load, p_.f_min * load + 1e-3);
  }
  const bool warm = mask == last_stance_mask_;
  last_stance_mask_ = mask;
  const QpResult res = qp_.solve(H, g_.head(nv), C, lb_.head(m), ub_.head(m), x_.head(nv), warm);
  out_.status = res.status;
  out_.wrench_out.noalias() = A * x_.head(nv);
  for (int l = 0; l < kNumLegs; ++l) {
    if (col[l] >= 0 && x_.segment<3>(3 * col[l]).allFinite()) out_.F[l] = x_.segment<3>(3 * col[l]);
  }
  return out_;
}

}  // namespace sag::locomotion
