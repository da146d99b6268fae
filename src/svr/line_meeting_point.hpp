#pragma once
// The bias estimate of the SMO's sphere selection (p = 2) when no row is free. Each row on its ball fixes
// b only to a ray w_i - s n_i (bias_set.hpp), and at the optimum every such ray passes through
// the one b; the point nearest to their lines in least squares,
//   minimize  sum_i || (I - n_i n_i^T) (b - w_i) ||^2,
// is that b there and a consistent estimate near it (the mean of free points is undefined).
// Private to the solver.

#include <Eigen/Core>

namespace rigdrive::svr::detail {

class LineMeetingPoint {
 public:
  explicit LineMeetingPoint(Eigen::Index d);
  // The line through w with unit direction n.
  void add(const double* w, const double* n);
  // Writes the least-squares point to b; false (b untouched) when the lines do not fix one
  // (none, or all nearly parallel).
  bool solve(double* b) const;

 private:
  Eigen::MatrixXd A_;  // sum (I - n n^T)
  Eigen::VectorXd r_;  // sum (I - n n^T) w
  Eigen::Index lines_ = 0;
};

}  // namespace rigdrive::svr::detail
