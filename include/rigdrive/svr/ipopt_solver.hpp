#pragma once
// Reference solver: the same dual (dual.hpp) as a smooth nonlinear program for Ipopt, for small
// sets (l up to a few hundred: the Hessian K kron I_d is dense). With t_i >= ||G_i||_q as extra
// variables:
//   q = 2:   ||G_i||_2^2 - t_i^2 <= 0, t_i >= 0
//   q = 1:   -a_ik <= G_ik <= a_ik, sum_k a_ik <= C, and eps sum a_ik in the objective
//   q = inf: -t_i <= G_ik <= t_i
// with 0 <= t_i <= C, objective 1/2 G'(K kron I)G - y'G + eps sum t_i, and sum_i G_i = 0.

#include "rigdrive/svr/dual.hpp"

#include <Eigen/Core>

namespace rigdrive::svr {

struct IpoptResult {
  Eigen::MatrixXd gamma;  // l x d
  Eigen::VectorXd bias;   // d: the multiplier of sum_i G_i = 0, which is b
  double dual_objective = 0;
  bool converged = false;
  int status = 0;          // Ipopt's ApplicationReturnStatus
};

// tolerance: Ipopt's tol. Throws std::invalid_argument for l > max_size (memory ~ 8 l^2 d bytes).
IpoptResult solve_ipopt(const DualProblem& problem, double tolerance = 1e-10, Eigen::Index max_size = 2000);

}  // namespace rigdrive::svr
