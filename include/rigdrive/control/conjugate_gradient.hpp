#pragma once
// Conjugate gradients on a symmetric positive definite operator given as a function, with
// matrices as the vectors (the Frobenius inner product): how the Gauss-Newton steps solve their
// normal equations without forming J^T J.

#include <Eigen/Core>

#include <cmath>

namespace rigdrive::control {

struct CgSolution {
  Eigen::MatrixXd x;
  int iterations = 0;
  double relative_residual = 0;  // |b - A x| / |b| (0 for b = 0)
};

// From x = 0, until |b - A x| <= tolerance |b| or after max_iterations.
template <class Operator>
CgSolution conjugate_gradient(const Operator& apply, const Eigen::MatrixXd& b, int max_iterations, double tolerance) {
  CgSolution s{Eigen::MatrixXd::Zero(b.rows(), b.cols())};
  Eigen::MatrixXd r = b, p = b;
  double rr = r.squaredNorm();
  const double bb = b.squaredNorm();
  const double stop = tolerance * tolerance * bb;
  for (; s.iterations < max_iterations && rr > stop; ++s.iterations) {
    const Eigen::MatrixXd q = apply(p);
    const double alpha = rr / p.cwiseProduct(q).sum();
    s.x += alpha * p;
    r -= alpha * q;
    const double next = r.squaredNorm();
    p = r + (next / rr) * p;
    rr = next;
  }
  s.relative_residual = bb > 0 ? std::sqrt(rr / bb) : 0.0;
  return s;
}

}  // namespace rigdrive::control
