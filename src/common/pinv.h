// Damped least-squares pseudo-inverse (Nakamura & Hanafusa 1986, Maciejewski & Klein 1988).
//
// A^+ = A^T (A A^T + lambda^2 I)^-1 (wide A) or (A^T A + lambda^2 I)^-1 A^T (tall A), with
// lambda^2 = lambda_max^2 (1 - (s_min/eps)^2) when the smallest singular value s_min falls below eps and 0
// otherwise: exact away from singularities, bounded (|A^+| <= 1 / (2 lambda)) at them. The Gen3 wrist is
// singular when J6 = 0 (J5 and J7 aligned). Fixed-size; no heap allocation.
#pragma once

#include <algorithm>
#include <cmath>

#include <Eigen/Dense>

namespace sag {

struct DampingParams {
  double eps = 0.05;         // singular value below which damping starts
  double lambda_max = 0.05;  // damping at an exact singularity
};

template <int Rows, int Cols>
Eigen::Matrix<double, Cols, Rows> dampedPinv(const Eigen::Matrix<double, Rows, Cols>& A, const DampingParams& p,
                                             double* lambda_out = nullptr) {
  constexpr int K = Rows < Cols ? Rows : Cols;
  Eigen::Matrix<double, K, K> G;
  if constexpr (Rows <= Cols) {
    G.noalias() = A * A.transpose();
  } else {
    G.noalias() = A.transpose() * A;
  }
  // Eigenvalues of the Gram matrix are the squared singular values.
  const double s2_min = std::max(0.0, Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, K, K>>(
                                          G, Eigen::EigenvaluesOnly).eigenvalues()(0));
  const double s_min = std::sqrt(s2_min);
  double lambda2 = 0;
  if (s_min < p.eps) lambda2 = p.lambda_max * p.lambda_max * (1.0 - (s_min / p.eps) * (s_min / p.eps));
  if (lambda_out) *lambda_out = std::sqrt(lambda2);
  G.diagonal().array() += lambda2 + 1e-12;  // the tiny term keeps an exactly rank-deficient G invertible
  if constexpr (Rows <= Cols) {
    return A.transpose() * G.ldlt().solve(Eigen::Matrix<double, K, K>::Identity());
  } else {
    return G.ldlt().solve(A.transpose());
  }
}

}  // namespace sag
