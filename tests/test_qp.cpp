// QpSolver (dense Goldfarb-Idnani) against closed forms, KKT certificates and two independent
// solvers (ALGLIB minqp, IPOPT) on random trunk-controller problems (eq. 2 of the paper).
#include "robot/locomotion/qp_solver.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <new>
#include <random>
#include <vector>

#include "IpIpoptApplication.hpp"
#include "IpTNLP.hpp"
#include "optimization.h"  // ALGLIB

#include "support/alloc_counter.h"
#include "support/trunk_qp_problems.h"

namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;
using sag::locomotion::QpBound;
using sag::locomotion::QpResult;
using sag::locomotion::QpSolver;
using sag::locomotion::QpStatus;

constexpr double kInf = std::numeric_limits<double>::infinity();

using Qp = sag::test::TrunkQp;
using sag::test::makeTrunkQp;
using sag::skew;

double cost(const Qp& p, const VectorXd& x) {
  if (p.feet == 0) return 0.5 * x.dot(p.H * x) + p.g.dot(x);
  const VectorXd e = p.A * x - p.W;
  return e.dot(p.qw.asDiagonal() * e) + p.r * x.squaredNorm();
}


// ---- Certificates ---------------------------------------------------------------------------
struct Certificate {
  double feasibility = 0;      // max row violation / (|c_i| (1 + |x|_inf))
  double stationarity = 0;     // |Hx + g - C'l|_inf / (1 + |H|_inf |x|_inf + |g|_inf)
  double sign = 0;             // wrong-signed multiplier mass / (1 + |l|_inf)
  double complementarity = 0;  // max |l_i| |c_i| dist_i / (1 + |H||x|^2 + |g||x|)
};

Certificate certify(const Qp& p, const VectorXd& x, const VectorXd& lambda) {
  Certificate c;
  const double xn = x.lpNorm<Eigen::Infinity>();
  const double hn = p.H.cwiseAbs().rowwise().sum().maxCoeff();
  const double gn = p.g.lpNorm<Eigen::Infinity>();
  const VectorXd cx = p.C * x;
  const double ln = lambda.size() ? lambda.lpNorm<Eigen::Infinity>() : 0.0;
  for (int i = 0; i < p.C.rows(); ++i) {
    const double ci = p.C.row(i).norm();
    const double viol = std::max({p.lb[i] - cx[i], cx[i] - p.ub[i], 0.0});
    c.feasibility = std::max(c.feasibility, viol / (ci * (1.0 + xn)));
    const double li = lambda[i];
    const bool has_lo = p.lb[i] > -kInf, has_hi = p.ub[i] < kInf;
    if ((li > 0 && !has_lo) || (li < 0 && !has_hi)) c.sign = std::max(c.sign, std::abs(li));
    const double dist = li > 0 ? cx[i] - p.lb[i] : (li < 0 ? p.ub[i] - cx[i] : 0.0);
    c.complementarity = std::max(c.complementarity, std::abs(li) * std::abs(dist));
  }
  c.sign /= 1.0 + ln;
  c.complementarity /= 1.0 + hn * xn * xn + gn * xn;
  const VectorXd res = p.H * x + p.g - p.C.transpose() * lambda;
  c.stationarity = res.lpNorm<Eigen::Infinity>() / (1.0 + hn * xn + gn);
  return c;
}

// ---- Reference solvers ----------------------------------------------------------------------
VectorXd solveAlglib(const Qp& p) {
  const int n = static_cast<int>(p.H.rows()), m = static_cast<int>(p.C.rows());
  alglib::real_2d_array a, c;
  alglib::real_1d_array b, al, au, s, x;
  a.setlength(n, n);
  b.setlength(n);
  s.setlength(n);
  for (int i = 0; i < n; ++i) {
    b[i] = p.g[i];
    s[i] = 1.0 / std::sqrt(p.H(i, i));  // natural scale of each variable
    for (int j = 0; j < n; ++j) a(i, j) = p.H(i, j);
  }
  alglib::minqpstate st;
  alglib::minqpreport rep;
  alglib::minqpcreate(n, st);
  alglib::minqpsetquadraticterm(st, a, false);
  alglib::minqpsetlinearterm(st, b);
  if (m > 0) {
    c.setlength(m, n);
    al.setlength(m);
    au.setlength(m);
    for (int i = 0; i < m; ++i) {
      al[i] = p.lb[i];
      au[i] = p.ub[i];
      for (int j = 0; j < n; ++j) c(i, j) = p.C(i, j);
    }
    alglib::minqpsetlc2dense(st, c, al, au, m);
  }
  alglib::minqpsetscale(st, s);
  // DENSE-AUL is the most accurate of ALGLIB's general-constraint QP solvers on these problems
  // (cost within 1e-8 relative of the optimum; DENSE-IPM at eps 1e-12 stays up to 4e-5 above it,
  // BLEIC up to 2e-4), so it gives the strictest comparison.
  alglib::minqpsetalgodenseaul(st, 1e-12, 1e4, 15);
  alglib::minqpoptimize(st);
  alglib::minqpresults(st, x, rep);
  VectorXd out(n);
  for (int i = 0; i < n; ++i) out[i] = x[i];
  return rep.terminationtype > 0 ? out : VectorXd::Constant(n, kInf);
}

class QpNlp : public Ipopt::TNLP {
 public:
  explicit QpNlp(const Qp& p) : p_(p) {}
  VectorXd x;

  bool get_nlp_info(Ipopt::Index& n, Ipopt::Index& m, Ipopt::Index& nnz_jac,
                    Ipopt::Index& nnz_h, IndexStyleEnum& style) override {
    n = static_cast<Ipopt::Index>(p_.H.rows());
    m = static_cast<Ipopt::Index>(p_.C.rows());
    nnz_jac = n * m;
    nnz_h = n * (n + 1) / 2;
    style = C_STYLE;
    return true;
  }
  bool get_bounds_info(Ipopt::Index n, Ipopt::Number* xl, Ipopt::Number* xu, Ipopt::Index m,
                       Ipopt::Number* gl, Ipopt::Number* gu) override {
    for (int i = 0; i < n; ++i) {
      xl[i] = -2e19;  // beyond nlp_lower_bound_inf: free
      xu[i] = 2e19;
    }
    for (int i = 0; i < m; ++i) {
      gl[i] = std::isinf(p_.lb[i]) ? -2e19 : p_.lb[i];
      gu[i] = std::isinf(p_.ub[i]) ? 2e19 : p_.ub[i];
    }
    return true;
  }
  bool get_starting_point(Ipopt::Index n, bool, Ipopt::Number* x0, bool, Ipopt::Number*,
                          Ipopt::Number*, Ipopt::Index, bool, Ipopt::Number*) override {
    for (int i = 0; i < n; ++i) x0[i] = 0.0;
    return true;
  }
  bool eval_f(Ipopt::Index n, const Ipopt::Number* xp, bool, Ipopt::Number& f) override {
    Eigen::Map<const VectorXd> xv(xp, n);
    f = 0.5 * xv.dot(p_.H * xv) + p_.g.dot(xv);
    return true;
  }
  bool eval_grad_f(Ipopt::Index n, const Ipopt::Number* xp, bool, Ipopt::Number* gf) override {
    Eigen::Map<const VectorXd> xv(xp, n);
    Eigen::Map<VectorXd>(gf, n) = p_.H * xv + p_.g;
    return true;
  }
  bool eval_g(Ipopt::Index n, const Ipopt::Number* xp, bool, Ipopt::Index m,
              Ipopt::Number* gv) override {
    Eigen::Map<VectorXd>(gv, m) = p_.C * Eigen::Map<const VectorXd>(xp, n);
    return true;
  }
  bool eval_jac_g(Ipopt::Index n, const Ipopt::Number*, bool, Ipopt::Index m, Ipopt::Index,
                  Ipopt::Index* row, Ipopt::Index* col, Ipopt::Number* val) override {
    int k = 0;
    for (int i = 0; i < m; ++i)
      for (int j = 0; j < n; ++j, ++k) {
        if (val) {
          val[k] = p_.C(i, j);
        } else {
          row[k] = i;
          col[k] = j;
        }
      }
    return true;
  }
  bool eval_h(Ipopt::Index n, const Ipopt::Number*, bool, Ipopt::Number obj_factor, Ipopt::Index,
              const Ipopt::Number*, bool, Ipopt::Index, Ipopt::Index* row, Ipopt::Index* col,
              Ipopt::Number* val) override {
    int k = 0;
    for (int i = 0; i < n; ++i)
      for (int j = 0; j <= i; ++j, ++k) {
        if (val) {
          val[k] = obj_factor * p_.H(i, j);
        } else {
          row[k] = i;
          col[k] = j;
        }
      }
    return true;
  }
  void finalize_solution(Ipopt::SolverReturn status, Ipopt::Index n, const Ipopt::Number* xp,
                         const Ipopt::Number*, const Ipopt::Number*, Ipopt::Index,
                         const Ipopt::Number*, const Ipopt::Number*, Ipopt::Number,
                         const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    // tol 1e-10 is not always reachable on the worst-conditioned problems; an answer at the
    // acceptable level (1e-8) is still feasible, and a less accurate reference can only make
    // "ours <= ref" easier, never fail it.
    const bool ok = status == Ipopt::SUCCESS || status == Ipopt::STOP_AT_ACCEPTABLE_POINT;
    x = ok ? VectorXd(Eigen::Map<const VectorXd>(xp, n)) : VectorXd::Constant(n, kInf);
  }

 private:
  const Qp& p_;
};

class Ipopt1 {
 public:
  Ipopt1() : app_(IpoptApplicationFactory()) {
    app_->Options()->SetIntegerValue("print_level", 0);
    app_->Options()->SetStringValue("sb", "yes");
    app_->Options()->SetNumericValue("tol", 1e-10);
    app_->Options()->SetNumericValue("acceptable_tol", 1e-8);
    // No relaxation of the bounds: IPOPT's answer is then strictly feasible, so it can only be
    // suboptimal, never "better" by cutting a corner.
    app_->Options()->SetNumericValue("bound_relax_factor", 0.0);
    app_->Options()->SetStringValue("hessian_constant", "yes");
    app_->Options()->SetStringValue("jac_c_constant", "yes");
    app_->Options()->SetStringValue("jac_d_constant", "yes");
    app_->Options()->SetStringValue("mu_strategy", "adaptive");
    app_->Options()->SetIntegerValue("max_iter", 500);
    app_->Initialize();
  }
  VectorXd solve(const Qp& p) {
    Ipopt::SmartPtr<QpNlp> nlp = new QpNlp(p);
    app_->OptimizeTNLP(Ipopt::SmartPtr<Ipopt::TNLP>(GetRawPtr(nlp)));
    return nlp->x;
  }

 private:
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app_;
};

// First-order change of the cost when a reference point violates rows by viol_i: a reference can
// look better than the optimum by up to sum |lambda_i| |c_i| dist_i (plus rounding).
double violationCredit(const Qp& p, const VectorXd& lambda, const VectorXd& x) {
  const VectorXd cx = p.C * x;
  double credit = 0.0;
  for (int i = 0; i < p.C.rows(); ++i)
    credit += std::abs(lambda[i]) * std::max({p.lb[i] - cx[i], cx[i] - p.ub[i], 0.0});
  return credit;
}

QpResult solveInto(QpSolver& s, const Qp& p, VectorXd& x, bool warm = false) {
  x.resize(p.H.rows());
  return s.solve(p.H, p.g, p.C, p.lb, p.ub, x, warm);
}

// ---- Closed forms ---------------------------------------------------------------------------
TEST(QpSolver, UnconstrainedMinimum) {
  QpSolver s(4, 4);
  MatrixXd H(3, 3);
  H << 4, 1, 0, 1, 3, 0.5, 0, 0.5, 2;
  const VectorXd g = (VectorXd(3) << 1, -2, 3).finished();
  const VectorXd expect = -H.llt().solve(g);
  VectorXd x(3);
  // No rows at all, then rows that are inactive at the unconstrained minimum.
  auto r = s.solve(H, g, MatrixXd::Zero(0, 3), VectorXd(0), VectorXd(0), x);
  ASSERT_EQ(r.status, QpStatus::Optimal);
  EXPECT_LT((x - expect).norm(), 1e-12 * (1 + expect.norm()));
  EXPECT_EQ(r.num_active, 0);
  EXPECT_EQ(r.iterations, 0);
  EXPECT_NEAR(r.objective, 0.5 * expect.dot(g), 1e-12);

  const MatrixXd C = MatrixXd::Identity(3, 3);
  const VectorXd lb = VectorXd::Constant(3, -10), ub = VectorXd::Constant(3, 10);
  r = s.solve(H, g, C, lb, ub, x);
  ASSERT_EQ(r.status, QpStatus::Optimal);
  EXPECT_LT((x - expect).norm(), 1e-12 * (1 + expect.norm()));
  EXPECT_EQ(s.multipliers().size(), 3);
  EXPECT_EQ(s.multipliers().cwiseAbs().maxCoeff(), 0.0);
}

// min 0.5 x'Hx + g'x s.t. a'x = b: x = x0 + H^-1 a t, t = (b - a'x0) / (a'H^-1 a), lambda = t.
struct OneRow {
  VectorXd x;
  double lambda;
};
OneRow oneRowSolution(const MatrixXd& H, const VectorXd& g, const VectorXd& a, double b) {
  const VectorXd x0 = -H.llt().solve(g);
  const VectorXd hia = H.llt().solve(a);
  const double t = (b - a.dot(x0)) / a.dot(hia);
  return {x0 + t * hia, t};
}

TEST(QpSolver, OneActiveBound) {
  QpSolver s(3, 3);
  MatrixXd H(3, 3);
  H << 5, 1, 0.5, 1, 4, 1, 0.5, 1, 3;
  const VectorXd g = (VectorXd(3) << -4, 2, -1).finished();
  const VectorXd a = (VectorXd(3) << 1, 1, 0).finished();
  const VectorXd x0 = -H.llt().solve(g);
  MatrixXd C(2, 3);
  C.row(0) = a.transpose();
  C.row(1) << 0, 0, 1;  // inactive: x2 <= 100
  VectorXd x(3);

  // Lower bound above the unconstrained value: active, lambda > 0.
  const double b_lo = a.dot(x0) + 0.7;
  const OneRow lo = oneRowSolution(H, g, a, b_lo);
  auto r = s.solve(H, g, C, (VectorXd(2) << b_lo, -kInf).finished(),
                   (VectorXd(2) << kInf, 100).finished(), x);
  ASSERT_EQ(r.status, QpStatus::Optimal);
  EXPECT_LT((x - lo.x).norm(), 1e-12 * (1 + lo.x.norm()));
  EXPECT_NEAR(s.multipliers()[0], lo.lambda, 1e-12 * (1 + std::abs(lo.lambda)));
  EXPECT_GT(s.multipliers()[0], 0);
  EXPECT_EQ(s.multipliers()[1], 0);
  EXPECT_EQ(s.activeBound(0), QpBound::Lower);
  EXPECT_EQ(s.activeBound(1), QpBound::Inactive);
  EXPECT_EQ(r.num_active, 1);

  // Upper bound below it: active, lambda < 0 (H x + g = C' lambda).
  const double b_hi = a.dot(x0) - 0.3;
  const OneRow hi = oneRowSolution(H, g, a, b_hi);
  r = s.solve(H, g, C, (VectorXd(2) << -5, -kInf).finished(),
              (VectorXd(2) << b_hi, 100).finished(), x);
  ASSERT_EQ(r.status, QpStatus::Optimal);
  EXPECT_LT((x - hi.x).norm(), 1e-12 * (1 + hi.x.norm()));
  EXPECT_NEAR(s.multipliers()[0], hi.lambda, 1e-12 * (1 + std::abs(hi.lambda)));
  EXPECT_LT(s.multipliers()[0], 0);
  EXPECT_EQ(s.activeBound(0), QpBound::Upper);

  // Row scaling does not change the point; the multiplier scales inversely.
  MatrixXd C2 = C;
  C2.row(0) *= 1e3;
  r = s.solve(H, g, C2, (VectorXd(2) << -5e3, -kInf).finished(),
              (VectorXd(2) << b_hi * 1e3, 100).finished(), x);
  ASSERT_EQ(r.status, QpStatus::Optimal);
  EXPECT_LT((x - hi.x).norm(), 1e-12 * (1 + hi.x.norm()));
  EXPECT_NEAR(s.multipliers()[0] * 1e3, hi.lambda, 1e-12 * (1 + std::abs(hi.lambda)));
}

TEST(QpSolver, EqualityRows) {
  QpSolver s(3, 4);
  MatrixXd H(3, 3);
  H << 2, 0.5, 0, 0.5, 1, 0.2, 0, 0.2, 3;
  const VectorXd g = (VectorXd(3) << 1, 1, 1).finished();
  const VectorXd a = (VectorXd(3) << 1, 2, 3).finished();
  const VectorXd x0 = -H.llt().solve(g);
  // An equality either side of the unconstrained value: the multiplier takes either sign.
  for (double shift : {-2.0, 1.5}) {
    const double b = a.dot(x0) + shift;
    const OneRow e = oneRowSolution(H, g, a, b);
    VectorXd x(3);
    MatrixXd C(1, 3);
    C.row(0) = a.transpose();
    const VectorXd bv = VectorXd::Constant(1, b);
    const auto r = s.solve(H, g, C, bv, bv, x);
    ASSERT_EQ(r.status, QpStatus::Optimal);
    EXPECT_LT((x - e.x).norm(), 1e-12 * (1 + e.x.norm()));
    EXPECT_NEAR(s.multipliers()[0], e.lambda, 1e-12 * (1 + std::abs(e.lambda)));
    EXPECT_EQ(s.activeBound(0), QpBound::Equality);
  }
  // Two equalities fix a line, a third (dependent, consistent) row repeats them, an inactive bound:
  // closed form from the KKT system of the two independent rows.
  MatrixXd C(4, 3);
  C << 1, 0, 0, 0, 1, 1, 2, 1, 1, 0, 0, 1;
  const VectorXd lb = (VectorXd(4) << 1, 2, 4, -kInf).finished();
  const VectorXd ub = (VectorXd(4) << 1, 2, 4, 50).finished();
  MatrixXd K = MatrixXd::Zero(5, 5);
  K.topLeftCorner(3, 3) = H;
  K.block(0, 3, 3, 2) = C.topRows(2).transpose();
  K.block(3, 0, 2, 3) = C.topRows(2);
  VectorXd rhs(5);
  rhs << -g, 1, 2;
  const VectorXd sol = K.fullPivLu().solve(rhs);
  VectorXd x(3);
  const auto r = s.solve(H, g, C, lb, ub, x);
  ASSERT_EQ(r.status, QpStatus::Optimal);
  EXPECT_LT((x - sol.head(3)).norm(), 1e-12 * (1 + sol.norm()));
  const VectorXd l = s.multipliers();
  // Only the combination C' lambda is unique when rows are dependent.
  EXPECT_LT((H * x + g - C.transpose() * l).norm(), 1e-12 * (1 + g.norm()));
}

TEST(QpSolver, DuplicateAndScaledRowsAreHandled) {
  // Each friction row twice (once scaled by 10): linearly dependent actives must not break R.
  std::mt19937 rng(7);
  QpSolver s(12, 40), ref(12, 40);
  for (int t = 0; t < 50; ++t) {
    const Qp p = makeTrunkQp(rng, 4);
    Qp d = p;
    d.C.resize(2 * p.C.rows(), p.C.cols());
    d.C << p.C, 10.0 * p.C;
    d.lb.resize(2 * p.lb.size());
    d.ub.resize(2 * p.ub.size());
    d.lb << p.lb, 10.0 * p.lb;
    d.ub << p.ub, 10.0 * p.ub;
    VectorXd x, xr;
    ASSERT_EQ(solveInto(s, d, x).status, QpStatus::Optimal);
    ASSERT_EQ(solveInto(ref, p, xr).status, QpStatus::Optimal);
    EXPECT_LT((x - xr).lpNorm<Eigen::Infinity>(), 1e-9 * (1 + xr.lpNorm<Eigen::Infinity>()));
    const Certificate c = certify(d, x, s.multipliers());
    EXPECT_LT(c.feasibility, 1e-6);
    EXPECT_LT(c.stationarity, 1e-9);
    EXPECT_LT(c.sign, 1e-12);
  }
}

// ---- Infeasible and invalid input -----------------------------------------------------------
TEST(QpSolver, InfeasibleProblemsAreFlaggedWithFiniteX) {
  std::mt19937 rng(3);
  QpSolver s(12, 24);
  VectorXd x;
  // f_min > f_max on one foot.
  Qp p = makeTrunkQp(rng, 4);
  p.lb[4] = 500;
  p.ub[4] = 400;
  auto r = solveInto(s, p, x);
  EXPECT_EQ(r.status, QpStatus::Infeasible);
  EXPECT_TRUE(x.allFinite());
  // Best effort: the offending row sits at its midpoint, the others hold.
  EXPECT_NEAR(x[2], 450, 1e-6);

  // Contradictory rows: x0 + x1 >= 2 and x0 + x1 <= 1 as separate rows.
  {
    const MatrixXd H = MatrixXd::Identity(2, 2);
    const VectorXd g = VectorXd::Zero(2);
    MatrixXd C(2, 2);
    C << 1, 1, 1, 1;
    const VectorXd lb = (VectorXd(2) << 2, -kInf).finished();
    const VectorXd ub = (VectorXd(2) << kInf, 1).finished();
    VectorXd y(2);
    r = s.solve(H, g, C, lb, ub, y);
    EXPECT_EQ(r.status, QpStatus::Infeasible);
    EXPECT_TRUE(y.allFinite());
    // Contradictory equalities.
    const VectorXd e1 = (VectorXd(2) << 1, 2).finished();
    r = s.solve(H, g, C, e1, e1, y);
    EXPECT_EQ(r.status, QpStatus::Infeasible);
    EXPECT_TRUE(y.allFinite());
    // A zero row whose bounds exclude 0.
    MatrixXd Z = MatrixXd::Zero(1, 2);
    r = s.solve(H, g, Z, VectorXd::Constant(1, 1.0), VectorXd::Constant(1, kInf), y);
    EXPECT_EQ(r.status, QpStatus::Infeasible);
    EXPECT_TRUE(y.allFinite());
  }
  // Friction cone with f_z forced negative: a combination of three rows.
  p = makeTrunkQp(rng, 2);
  p.lb[4] = -kInf;
  p.ub[4] = -10;
  r = solveInto(s, p, x);
  EXPECT_EQ(r.status, QpStatus::Infeasible);
  EXPECT_TRUE(x.allFinite());

  // A warm solve after an infeasible one starts cold and is right.
  p = makeTrunkQp(rng, 4);
  VectorXd xc;
  QpSolver cold(12, 24);
  ASSERT_EQ(solveInto(cold, p, xc).status, QpStatus::Optimal);
  r = solveInto(s, p, x, true);
  EXPECT_EQ(r.status, QpStatus::Optimal);
  EXPECT_FALSE(r.warm_started);
  EXPECT_LT((x - xc).norm(), 1e-9 * (1 + xc.norm()));
}

TEST(QpSolver, InvalidInputIsFlaggedWithZeroX) {
  std::mt19937 rng(5);
  QpSolver s(12, 24);
  const Qp p = makeTrunkQp(rng, 4);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  auto expectInvalid = [&](const Qp& q) {
    VectorXd x = VectorXd::Constant(q.H.rows(), 3.0);
    const auto r = s.solve(q.H, q.g, q.C, q.lb, q.ub, x);
    EXPECT_EQ(r.status, QpStatus::InvalidInput);
    EXPECT_TRUE(x.isZero(0));
  };
  Qp q = p;
  q.H(3, 4) = nan;
  expectInvalid(q);
  q = p;
  q.g[0] = nan;
  expectInvalid(q);
  q = p;
  q.C(2, 2) = kInf;
  expectInvalid(q);
  q = p;
  q.lb[4] = nan;
  expectInvalid(q);
  q = p;
  q.lb[1] = kInf;  // a lower bound of +inf is not a constraint anyone means
  expectInvalid(q);
  q = p;
  q.ub[1] = -kInf;
  expectInvalid(q);
  q = p;
  q.H(0, 0) = -1;  // not positive definite
  expectInvalid(q);
  q = p;
  q.H.setZero();
  expectInvalid(q);
  // Sizes: inconsistent, or beyond the capacity given at construction.
  QpSolver small(6, 10);
  VectorXd x(12);
  EXPECT_EQ(small.solve(p.H, p.g, p.C, p.lb, p.ub, x).status, QpStatus::InvalidInput);
  EXPECT_TRUE(x.isZero(0));
  VectorXd x2(12);
  EXPECT_EQ(s.solve(p.H, p.g, p.C, p.lb.head(5), p.ub.head(5), x2).status,
            QpStatus::InvalidInput);
  // A valid problem afterwards is solved normally.
  EXPECT_EQ(s.solve(p.H, p.g, p.C, p.lb, p.ub, x2).status, QpStatus::Optimal);
}

TEST(QpSolver, IterationCapReturnsFiniteX) {
  std::mt19937 rng(11);
  for (int t = 0; t < 100; ++t) {
    const Qp p = makeTrunkQp(rng, 4);
    QpSolver full(12, 20);
    VectorXd x;
    const auto r = solveInto(full, p, x);
    ASSERT_EQ(r.status, QpStatus::Optimal);
    if (r.iterations < 2) continue;
    QpSolver capped(12, 20, 1);
    const auto rc = solveInto(capped, p, x);
    EXPECT_EQ(rc.status, QpStatus::MaxIterations);
    EXPECT_EQ(rc.iterations, 1);
    EXPECT_TRUE(x.allFinite());
    return;
  }
  FAIL() << "no problem needed two iterations";
}

// ---- Random trunk problems vs certificates, ALGLIB and IPOPT ---------------------------------
TEST(QpSolver, RandomTrunkProblemsMatchReferences) {
  std::mt19937 rng(20240611);
  QpSolver s(12, 20);
  Ipopt1 ipopt;
  int with_active = 0, alglib_failed = 0, ipopt_failed = 0;
  double worst_feas = 0, worst_stat = 0, worst_sign = 0, worst_comp = 0;
  // (ours - ref) / (1 + ref): the max says how close a reference came to beating us, the min how
  // far above the optimum it stopped.
  double worst_vs_alglib = -kInf, worst_vs_ipopt = -kInf, best_vs_alglib = kInf,
         best_vs_ipopt = kInf;
  const int kProblems = 1000;
  for (int t = 0; t < kProblems; ++t) {
    const Qp p = makeTrunkQp(rng, t % 2 == 0 ? 4 : 2);
    VectorXd x;
    const QpResult r = solveInto(s, p, x);
    ASSERT_EQ(r.status, QpStatus::Optimal) << "problem " << t;
    const VectorXd lambda = s.multipliers();
    with_active += r.num_active > 0;

    const Certificate c = certify(p, x, lambda);
    worst_feas = std::max(worst_feas, c.feasibility);
    worst_stat = std::max(worst_stat, c.stationarity);
    worst_sign = std::max(worst_sign, c.sign);
    worst_comp = std::max(worst_comp, c.complementarity);
    // Primal: the brief's 1e-6 scaled (the solver's own threshold is 1e-9).
    EXPECT_LT(c.feasibility, 1e-6) << "problem " << t;
    // Dual: rounding of the Givens-updated J (|J| <= |L^-1| ~ 1/sqrt(lambda_min(H)) ~ 1e2 here)
    // times eps times the O(10) updates gives ~1e-12 relative; 1e-9 leaves three digits.
    EXPECT_LT(c.stationarity, 1e-9) << "problem " << t;
    EXPECT_LT(c.sign, 1e-9) << "problem " << t;
    EXPECT_LT(c.complementarity, 1e-9) << "problem " << t;

    const double ours = cost(p, x);
    // The costs are ~1e2..1e6 and computed without cancellation; 1e-9 relative covers rounding.
    const VectorXd xa = solveAlglib(p);
    if (xa.allFinite()) {
      const double ref = cost(p, xa);
      const double slack = 1e-9 * (1 + std::abs(ref)) + violationCredit(p, lambda, xa);
      EXPECT_LE(ours, ref + slack) << "problem " << t << " vs ALGLIB";
      worst_vs_alglib = std::max(worst_vs_alglib, (ours - ref) / (1 + std::abs(ref)));
      best_vs_alglib = std::min(best_vs_alglib, (ours - ref) / (1 + std::abs(ref)));
    } else {
      ++alglib_failed;
    }
    const VectorXd xi = ipopt.solve(p);
    if (xi.allFinite()) {
      const double ref = cost(p, xi);
      const double slack = 1e-9 * (1 + std::abs(ref)) + violationCredit(p, lambda, xi);
      EXPECT_LE(ours, ref + slack) << "problem " << t << " vs IPOPT";
      worst_vs_ipopt = std::max(worst_vs_ipopt, (ours - ref) / (1 + std::abs(ref)));
      best_vs_ipopt = std::min(best_vs_ipopt, (ours - ref) / (1 + std::abs(ref)));
    } else {
      ++ipopt_failed;
    }
  }
  std::printf(
      "[qp] %d/%d with active bounds; worst feas %.2e stat %.2e sign %.2e compl %.2e; "
      "(ours-ref)/(1+ref) in [%.1e, %.1e] vs ALGLIB, [%.1e, %.1e] vs IPOPT; reference failures "
      "ALGLIB %d IPOPT %d\n",
      with_active, kProblems, worst_feas, worst_stat, worst_sign, worst_comp, best_vs_alglib,
      worst_vs_alglib, best_vs_ipopt, worst_vs_ipopt, alglib_failed, ipopt_failed);
  // The generator must exercise both regimes, or the comparison says little.
  EXPECT_GT(with_active, kProblems * 3 / 10);
  EXPECT_LT(with_active, kProblems * 7 / 10);
  EXPECT_LT(alglib_failed, kProblems / 100);
  EXPECT_LT(ipopt_failed, kProblems / 100);
}

// General dense problems at the capacity the solver is built for (n <= 24, m <= 60): random SPD H
// with condition up to 1e6, random rows of every kind (equalities, one- and two-sided, duplicates),
// bounds placed around a known feasible point, some with zero slack so degenerate vertices occur.
Qp makeDenseQp(std::mt19937& rng) {
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  std::normal_distribution<double> gauss(0.0, 1.0);
  auto U = [&](double a, double b) { return a + (b - a) * u01(rng); };
  const int n = 2 + static_cast<int>(u01(rng) * 23);
  const int m = static_cast<int>(u01(rng) * 61);
  Qp p;
  const MatrixXd M = MatrixXd::NullaryExpr(n, n, [&] { return gauss(rng); });
  const Eigen::HouseholderQR<MatrixXd> qr(M);
  const MatrixXd Qm = qr.householderQ();
  VectorXd eig(n);
  const double log_cond = U(0.0, 6.0);
  for (int i = 0; i < n; ++i) eig[i] = std::pow(10.0, log_cond * u01(rng));
  p.H = Qm * eig.asDiagonal() * Qm.transpose();
  p.H = 0.5 * (p.H + p.H.transpose()).eval();
  p.g = 10.0 * VectorXd::NullaryExpr(n, [&] { return gauss(rng); });
  const VectorXd xf = VectorXd::NullaryExpr(n, [&] { return gauss(rng); });
  p.C = MatrixXd::NullaryExpr(m, n, [&] { return gauss(rng); });
  p.lb.resize(m);
  p.ub.resize(m);
  int equalities = 0;
  for (int i = 0; i < m; ++i) {
    if (i > 0 && u01(rng) < 0.05) p.C.row(i) = U(0.1, 10.0) * p.C.row(i - 1);  // dependent row
    if (u01(rng) < 0.3) p.C.row(i) *= U(1e-2, 1e2);                             // badly scaled
    const double v = p.C.row(i).dot(xf);
    auto slack = [&] { return u01(rng) < 0.2 ? 0.0 : U(0.0, 2.0) * p.C.row(i).norm(); };
    const double kind = u01(rng);
    if (kind < 0.1 && equalities < n / 3 && p.C.row(i).norm() > 0) {
      p.lb[i] = p.ub[i] = v;
      ++equalities;
    } else if (kind < 0.4) {
      p.lb[i] = v - slack();
      p.ub[i] = kInf;
    } else if (kind < 0.7) {
      p.lb[i] = -kInf;
      p.ub[i] = v + slack();
    } else {
      p.lb[i] = v - slack();
      p.ub[i] = v + slack();
    }
  }
  return p;
}

TEST(QpSolver, RandomDenseProblemsMatchIpopt) {
  std::mt19937 rng(424242);
  QpSolver s(24, 60);
  Ipopt1 ipopt;
  int ipopt_failed = 0, max_iter = 0;
  double worst_stat = 0, worst_feas = 0, worst_vs_ipopt = -kInf;
  const int kProblems = 300;
  for (int t = 0; t < kProblems; ++t) {
    const Qp p = makeDenseQp(rng);
    VectorXd x;
    const QpResult r = solveInto(s, p, x);
    ASSERT_EQ(r.status, QpStatus::Optimal) << "problem " << t;
    max_iter = std::max(max_iter, r.iterations);
    const VectorXd lambda = s.multipliers();
    const Certificate c = certify(p, x, lambda);
    worst_stat = std::max(worst_stat, c.stationarity);
    worst_feas = std::max(worst_feas, c.feasibility);
    EXPECT_LT(c.feasibility, 1e-6) << "problem " << t;
    // cond(H) up to 1e6 here: |J| ~ 1e3, rounding ~1e-13 relative after the updates.
    EXPECT_LT(c.stationarity, 1e-9) << "problem " << t;
    EXPECT_LT(c.sign, 1e-9) << "problem " << t;
    EXPECT_LT(c.complementarity, 1e-9) << "problem " << t;
    const VectorXd xi = ipopt.solve(p);
    if (!xi.allFinite()) {
      ++ipopt_failed;
      continue;
    }
    const double ours = cost(p, x), ref = cost(p, xi);
    const double scale = 1 + std::abs(ref) + p.g.norm() * xi.norm();  // f = 0.5x'Hx + g'x cancels
    EXPECT_LE(ours, ref + 1e-9 * scale + violationCredit(p, lambda, xi)) << "problem " << t;
    worst_vs_ipopt = std::max(worst_vs_ipopt, (ours - ref) / scale);
  }
  std::printf("[qp] dense: worst feas %.2e stat %.2e, max (ours-ref)/scale vs IPOPT %.2e, "
              "max iterations %d, IPOPT failures %d\n",
              worst_feas, worst_stat, worst_vs_ipopt, max_iter, ipopt_failed);
  EXPECT_LT(ipopt_failed, kProblems / 50);
}

// ---- Warm start -----------------------------------------------------------------------------
// 1 kHz trunk problems from a slowly varying gait: feet sway, the wrench oscillates through the
// friction and normal-force limits.
Qp slowTrunkQp(int k, int feet, std::uint32_t seed) {
  std::mt19937 rng(seed);
  Qp p = makeTrunkQp(rng, feet);
  const double t = 1e-3 * k;
  const double fz = 1373.0 * (1.0 + 0.4 * std::sin(2 * M_PI * 1.3 * t));
  p.W << 0.45 * fz * std::sin(2 * M_PI * 0.7 * t), 0.35 * fz * std::cos(2 * M_PI * 0.9 * t), fz,
      100 * std::sin(2 * M_PI * 1.1 * t), 150 * std::cos(2 * M_PI * 0.5 * t),
      50 * std::sin(2 * M_PI * 0.3 * t);
  for (int f = 0; f < feet; ++f) p.A.block<3, 3>(3, 3 * f) += skew(Eigen::Vector3d(
                                     0.05 * std::sin(2 * M_PI * 0.8 * t + f), 0.0, 0.0));
  const int n = 3 * feet;
  p.H = 2.0 * (p.A.transpose() * p.qw.asDiagonal() * p.A + p.r * MatrixXd::Identity(n, n));
  p.g = -2.0 * p.A.transpose() * (p.qw.asDiagonal() * p.W);
  return p;
}

TEST(QpSolver, WarmStartMatchesColdInFewerIterations) {
  for (int feet : {4, 2}) {
    QpSolver cold(12, 20), warm(12, 20);
    long it_cold = 0, it_warm = 0;
    int warm_used = 0, with_active = 0;
    double worst = 0;
    const int kSteps = 3000;
    for (int k = 0; k < kSteps; ++k) {
      const Qp p = slowTrunkQp(k, feet, 99);
      VectorXd xc, xw;
      const auto rc = solveInto(cold, p, xc, false);
      const auto rw = solveInto(warm, p, xw, true);
      ASSERT_EQ(rc.status, QpStatus::Optimal);
      ASSERT_EQ(rw.status, QpStatus::Optimal);
      it_cold += rc.iterations;
      it_warm += rw.iterations;
      warm_used += rw.warm_started;
      with_active += rc.num_active > 0;
      // Same strictly convex problem: same minimiser up to the conditioning of H.
      worst = std::max(worst, (xc - xw).lpNorm<Eigen::Infinity>() /
                                  (1 + xc.lpNorm<Eigen::Infinity>()));
      const Certificate c = certify(p, xw, warm.multipliers());
      EXPECT_LT(c.stationarity, 1e-9);
      EXPECT_LT(c.sign, 1e-9);
      EXPECT_LT(c.feasibility, 1e-6);
    }
    std::printf("[qp] %d feet: mean iterations cold %.2f warm %.2f, warm used %d/%d, "
                "active in %d, max |x_w - x_c| rel %.1e\n",
                feet, double(it_cold) / kSteps, double(it_warm) / kSteps, warm_used, kSteps,
                with_active, worst);
    EXPECT_LT(worst, 1e-9);
    EXPECT_LT(it_warm, it_cold / 2);
    EXPECT_GT(warm_used, kSteps * 9 / 10);
    EXPECT_GT(with_active, kSteps / 5);
  }
}

TEST(QpSolver, WarmStartSurvivesAbruptChanges) {
  // Unrelated consecutive problems (and a change of size): same answer as cold every time.
  std::mt19937 rng(1234);
  QpSolver cold(12, 20), warm(12, 20);
  for (int k = 0; k < 400; ++k) {
    const Qp p = makeTrunkQp(rng, (k / 3) % 2 == 0 ? 4 : 2);
    VectorXd xc, xw;
    ASSERT_EQ(solveInto(cold, p, xc, false).status, QpStatus::Optimal);
    ASSERT_EQ(solveInto(warm, p, xw, true).status, QpStatus::Optimal);
    EXPECT_LT((xc - xw).lpNorm<Eigen::Infinity>(), 1e-9 * (1 + xc.lpNorm<Eigen::Infinity>()));
  }
}

// ---- Allocation-free solve ------------------------------------------------------------------
TEST(QpSolver, SolveDoesNotAllocate) {
  std::mt19937 rng(77);
  std::vector<Qp> problems;
  for (int k = 0; k < 40; ++k) problems.push_back(makeTrunkQp(rng, k % 3 == 0 ? 2 : 4));
  Qp infeasible = makeTrunkQp(rng, 4);
  infeasible.lb[4] = 10;
  infeasible.ub[4] = 5;
  Qp invalid = makeTrunkQp(rng, 4);
  invalid.g[3] = std::numeric_limits<double>::quiet_NaN();
  problems.push_back(infeasible);
  problems.push_back(invalid);
  for (int k = 0; k < 100; ++k) problems.push_back(slowTrunkQp(k, 4, 5));

  QpSolver s(12, 20);
  VectorXd x12(12), x6(6);
  int optimal = 0;
  long news = 0, mallocs = 0;
  for (int pass = 0; pass < 2; ++pass) {
    for (const Qp& p : problems) {
      VectorXd& x = p.H.rows() == 12 ? x12 : x6;
      g_news = 0;
      g_mallocs = 0;
      g_counting = true;
      const QpResult r = s.solve(p.H, p.g, p.C, p.lb, p.ub, x, pass == 1);
      (void)s.multipliers()[0];
      g_counting = false;
      news += g_news;
      mallocs += g_mallocs;
      optimal += r.status == QpStatus::Optimal;
    }
  }
  EXPECT_EQ(news, 0);
  EXPECT_EQ(mallocs, 0);
  EXPECT_EQ(optimal, 2 * (static_cast<int>(problems.size()) - 2));

  // As the trunk controller calls it: blocks of fixed-capacity storage (outer stride 12 / 20).
  MatrixXd Hs = MatrixXd::Zero(12, 12), Cs = MatrixXd::Zero(20, 12);
  VectorXd gs = VectorXd::Zero(12), lbs = VectorXd::Zero(20), ubs = VectorXd::Zero(20);
  VectorXd xs = VectorXd::Zero(12);
  QpSolver blocks(12, 20);
  for (int k = 0; k < 20; ++k) {
    const Qp& p = problems[k];
    const int n = static_cast<int>(p.H.rows()), m = static_cast<int>(p.C.rows());
    Hs.topLeftCorner(n, n) = p.H;
    Cs.topLeftCorner(m, n) = p.C;
    gs.head(n) = p.g;
    lbs.head(m) = p.lb;
    ubs.head(m) = p.ub;
    g_news = 0;
    g_mallocs = 0;
    g_counting = true;
    const QpResult r = blocks.solve(Hs.topLeftCorner(n, n), gs.head(n), Cs.topLeftCorner(m, n),
                                    lbs.head(m), ubs.head(m), xs.head(n), true);
    g_counting = false;
    EXPECT_EQ(g_news.load() + g_mallocs.load(), 0);
    ASSERT_EQ(r.status, QpStatus::Optimal);
    VectorXd x;
    solveInto(s, p, x);
    EXPECT_LT((xs.head(n) - x).norm(), 1e-9 * (1 + x.norm()));
  }
  // The counters do count: a heap Eigen vector and a std::vector are seen.
  g_news = 0;
  g_mallocs = 0;
  g_counting = true;
  {
    VectorXd v(100);
    std::vector<int> w(10);
    v[0] = w[0];
  }
  g_counting = false;
  EXPECT_GT(g_mallocs.load(), 0);
  EXPECT_GT(g_news.load(), 0);
}

}  // namespace
