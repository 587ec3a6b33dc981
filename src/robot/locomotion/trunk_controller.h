// TrunkController (paper, Sec. II-B; Focchi et al. 2017): a desired base wrench from PD on the base pose
// (eq. 3-4) plus the full-model compensation of gravity and of the legs' and arm's dynamic coupling on the
// base (h_b of eq. 1), mapped to ground reaction forces of the stance feet by the QP of eq. 2:
//
//   min_F || A F - W_d ||_Q^2 + || F ||_R^2   s.t.  friction pyramids, f_min <= f_z <= f_max,
//   A = [ I ... I ; [p_c1 - p_b]x ... [p_cn - p_b]x ]  (world frame, moments about the trunk origin).
//
// Swing feet carry no force. Allocation-free after construction; the QP is warm-started.
#pragma once

#include <array>

#include <Eigen/Dense>

#include "robot/locomotion/gait.h"
#include "robot/locomotion/qp_solver.h"
#include "robot/model/robot_model.h"

namespace sag::locomotion {

struct TrunkParams {
  Eigen::Vector3d kp_lin{2000, 2000, 6000};  // K_b [N/m], world axes
  Eigen::Vector3d kd_lin{700, 700, 900};     // D_b [N s/m]
  Eigen::Vector3d kp_ang{2000, 3000, 1500};  // K_r [N m/rad], roll pitch yaw (horizontal-frame axes)
  Eigen::Vector3d kd_ang{200, 300, 250};     // D_r [N m s/rad]
  double max_position_error_m = 0.1;         // x-y position error is clipped: velocity tracking dominates
  double mu = 0.6;                           // friction coefficient used by the controller
  double f_min = 10.0;                       // [N] keeps a stance foot loaded
  double f_max = 1500.0;                     // [N] per foot
  Eigen::Matrix<double, 6, 1> Q = (Eigen::Matrix<double, 6, 1>() << 1, 1, 1, 20, 20, 20).finished();
  double R = 5e-3;  // force regularisation: penalises internal forces, whose cost is otherwise flat
};

// The desired base motion, world frame.
struct BaseReference {
  Eigen::Vector3d pos = Eigen::Vector3d::Zero();
  Eigen::Vector3d vel = Eigen::Vector3d::Zero();
  Eigen::Matrix3d rot = Eigen::Matrix3d::Identity();
  Eigen::Vector3d angvel = Eigen::Vector3d::Zero();
};

struct GroundForces {
  std::array<Eigen::Vector3d, kNumLegs> F;  // force ON the robot at each foot, world [N]; 0 in swing
  Eigen::Matrix<double, 6, 1> wrench_des = Eigen::Matrix<double, 6, 1>::Zero();  // W_d
  Eigen::Matrix<double, 6, 1> wrench_out = Eigen::Matrix<double, 6, 1>::Zero();  // A F
  QpStatus status = QpStatus::Optimal;
  int stance_count = 0;
};

class TrunkController {
 public:
  explicit TrunkController(const TrunkParams& p);
  // (model, base reference, gait) => (ground reaction forces of the stance feet, eq. 2-4). Allocation-free.
  const GroundForces& update(const RobotModel& model, const BaseReference& ref, const GaitState& gait);
  const TrunkParams& params() const { return p_; }
  const QpSolver& solver() const { return qp_; }
  // The QP of the last update (0.5 x'Hx + g'x, lb <= Cx <= ub), for benchmarks and tests.
  int lastVars() const { return 3 * out_.stance_count; }
  int lastRows() const { return 5 * out_.stance_count; }
  auto lastH() const { return H_.topLeftCorner(lastVars(), lastVars()); }
  auto lastG() const { return g_.head(lastVars()); }
  auto lastC() const { return C_.topLeftCorner(lastRows(), lastVars()); }
  auto lastLb() const { return lb_.head(lastRows()); }
  auto lastUb() const { return ub_.head(lastRows()); }

 private:
  TrunkParams p_;
  QpSolver qp_;
  GroundForces out_;
  Eigen::MatrixXd A_, AtQ_, H_, C_;  // sized for four stance feet at construction
  Eigen::VectorXd g_, lb_, ub_, x_;
  int last_stance_mask_ = -1;
};

}  // namespace sag::locomotion
