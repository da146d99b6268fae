#include "line_meeting_point.hpp"

#include <Eigen/Eigenvalues>

namespace rigdrive::svr::detail {

LineMeetingPoint::LineMeetingPoint(Eigen::Index d) : A_(Eigen::MatrixXd::Zero(d, d)), r_(Eigen::VectorXd::Zero(d)) {}

void LineMeetingPoint::add(const double* w, const double* n) {
  const Eigen::Index d = r_.size();
  const Eigen::Map<const Eigen::VectorXd> wv(w, d), nv(n, d);
  const double nw = nv.dot(wv);
  A_.noalias() -= nv * nv.transpose();
  A_.diagonal().array() += 1.0;
  r_ += wv - nw * nv;
  ++lines_;
}

bool LineMeetingPoint::solve(double* b) const {
  if (lines_ == 0) return false;
  // A is symmetric positive semidefinite; its smallest eigenvalue is 0 exactly when all lines are
  // parallel, and small against the number of lines when they are nearly so: then b along their
  // common direction is noise.
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(A_);
  const double floor = 1e-9 * static_cast<double>(lines_);
  if (eig.eigenvalues().minCoeff() <= floor) return false;
  const Eigen::VectorXd x = eig.eigenvectors() * (eig.eigenvectors().transpose() * r_).cwiseQuotient(eig.eigenvalues());
  Eigen::Map<Eigen::VectorXd>(b, r_.size()) = x;
  return true;
}

}  // namespace rigdrive::svr::detail
