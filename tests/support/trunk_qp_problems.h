// Random trunk-controller QPs (eq. 2 of the paper) shared by tests/test_qp.cpp and bench/bench_qp.cpp:
// a 140 kg robot on 2 or 4 stance feet, random feet, wrench, weights, friction and force limits; about half
// the problems have an active bound.
#pragma once

#include <limits>
#include <random>

#include <Eigen/Dense>

#include "common/math.h"

namespace sag::test {

using Eigen::MatrixXd;
using Eigen::VectorXd;

struct TrunkQp {
  MatrixXd H, C;
  VectorXd g, lb, ub;
  // Trunk problems keep their least-squares form, so the cost ||A F - W||_Q^2 + r ||F||^2 can be
  // evaluated without the cancellation of 0.5 x'Hx + g'x against W'QW (~1e7).
  MatrixXd A;
  VectorXd W, qw;
  double r = 0.0;
  double mu = 0.0, fmin = 0.0, fmax = 0.0;
  int feet = 0;
};


// H and g of the least-squares form.
inline void assemble(TrunkQp& p) {
  const int n = static_cast<int>(p.A.cols());
  p.H = 2.0 * (p.A.transpose() * p.qw.asDiagonal() * p.A + p.r * MatrixXd::Identity(n, n));
  p.g = -2.0 * p.A.transpose() * (p.qw.asDiagonal() * p.W);
}

// Contact-force QP of the trunk controller for a 140 kg robot on `feet` stance feet, with random
// feet positions, desired wrench, weights, friction and normal force limits. The lateral force and
// moment spreads are chosen so that about half the problems have an active bound.
inline TrunkQp makeTrunkQp(std::mt19937& rng, int feet) {
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  auto U = [&](double a, double b) { return a + (b - a) * u01(rng); };
  static const double kSigns[4][2] = {{1, 1}, {1, -1}, {-1, 1}, {-1, -1}};  // FL FR RL RR
  int legs[4] = {0, 1, 2, 3};
  if (feet == 2) {  // a trot pair
    const bool fl_rr = u01(rng) < 0.5;
    legs[0] = fl_rr ? 0 : 1;
    legs[1] = fl_rr ? 3 : 2;
  }
  constexpr double kInf = std::numeric_limits<double>::infinity();
  TrunkQp p;
  p.feet = feet;
  const int n = 3 * feet;
  p.A = MatrixXd::Zero(6, n);
  for (int k = 0; k < feet; ++k) {
    const Eigen::Vector3d r(kSigns[legs[k]][0] * U(0.3, 0.6), kSigns[legs[k]][1] * U(0.2, 0.3),
                            U(-0.55, -0.45));
    p.A.block<3, 3>(0, 3 * k).setIdentity();
    p.A.block<3, 3>(3, 3 * k) = sag::skew(r);
  }
  const double fz = 140.0 * 9.81 * U(0.5, 1.5);
  p.W.resize(6);
  p.W << U(-0.5, 0.5) * fz, U(-0.5, 0.5) * fz, fz, U(-150, 150), U(-200, 200), U(-80, 80);
  p.qw.resize(6);
  p.qw << U(1, 10), U(1, 10), U(1, 10), U(10, 100), U(10, 100), U(10, 100);
  p.r = 1e-4 * U(0.5, 2.0);
  assemble(p);
  p.mu = U(0.5, 0.8);
  p.fmin = U(0.0, 20.0);
  p.fmax = U(1000.0, 2000.0);
  const int m = 5 * feet;
  p.C = MatrixXd::Zero(m, n);
  p.lb.resize(m);
  p.ub.resize(m);
  for (int k = 0; k < feet; ++k) {
    const int r0 = 5 * k, c0 = 3 * k;
    for (int axis = 0; axis < 2; ++axis) {  // |f_t| <= mu f_z as two rows each
      p.C(r0 + 2 * axis, c0 + axis) = 1.0;
      p.C(r0 + 2 * axis, c0 + 2) = -p.mu;
      p.lb[r0 + 2 * axis] = -kInf;
      p.ub[r0 + 2 * axis] = 0.0;
      p.C(r0 + 2 * axis + 1, c0 + axis) = 1.0;
      p.C(r0 + 2 * axis + 1, c0 + 2) = p.mu;
      p.lb[r0 + 2 * axis + 1] = 0.0;
      p.ub[r0 + 2 * axis + 1] = kInf;
    }
    p.C(r0 + 4, c0 + 2) = 1.0;
    p.lb[r0 + 4] = p.fmin;
    p.ub[r0 + 4] = p.fmax;
  }
  return p;
}

}  // namespace sag::test
