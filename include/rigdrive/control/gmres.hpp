#pragma once
// GMRES on a general (non-symmetric) operator given as a function, with matrices as the vectors
// (the Frobenius inner product): the Newton step through a rig's measured tangent, where each
// operator application is a play, so the Krylov space is kept whole (no restart) and small.

#include <Eigen/Dense>

#include <vector>

namespace rigdrive::control {

struct GmresSolution {
  Eigen::MatrixXd x;
  int vectors = 0;               // operator applications made
  double relative_residual = 0;  // |b - A x| / |b| as the Arnoldi relation gives it (0 for b = 0)
};

// From x = 0: x minimizes |b - A x| over the Krylov space of b of dimension max_vectors (fewer
// when the space closes, A's image of it lying in it to `breakdown` |b|). Modified Gram-Schmidt.
template <class Operator>
GmresSolution gmres(const Operator& apply, const Eigen::MatrixXd& b, int max_vectors, double breakdown = 1e-12) {
  GmresSolution s{Eigen::MatrixXd::Zero(b.rows(), b.cols())};
  const double beta = b.norm();
  if (!(beta > 0) || max_vectors < 1) return s;
  std::vector<Eigen::MatrixXd> basis{b / beta};
  Eigen::MatrixXd hessenberg = Eigen::MatrixXd::Zero(max_vectors + 1, max_vectors);
  int k = 0;
  while (k < max_vectors) {
    Eigen::MatrixXd w = apply(basis[static_cast<std::size_t>(k)]);
    for (int i = 0; i <= k; ++i) {
      hessenberg(i, k) = w.cwiseProduct(basis[static_cast<std::size_t>(i)]).sum();
      w -= hessenberg(i, k) * basis[static_cast<std::size_t>(i)];
    }
    hessenberg(k + 1, k) = w.norm();
    ++k;
    if (hessenberg(k, k - 1) < breakdown * beta) break;
    basis.push_back(w / hessenberg(k, k - 1));
  }
  s.vectors = k;
  Eigen::VectorXd rhs = Eigen::VectorXd::Zero(k + 1);
  rhs[0] = beta;
  const Eigen::MatrixXd h = hessenberg.topLeftCorner(k + 1, k);
  const Eigen::VectorXd y = h.colPivHouseholderQr().solve(rhs);
  for (int i = 0; i < k; ++i) s.x += y[i] * basis[static_cast<std::size_t>(i)];
  s.relative_residual = (h * y - rhs).norm() / beta;
  return s;
}

}  // namespace rigdrive::control
