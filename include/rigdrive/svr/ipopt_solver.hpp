#pragma once
// Reference solver: the same dual (dual.hpp) as a smooth nonlinear program for Ipopt, for small
// sets (l up to a few hundred: the Hessian K kron I_d is dense). Objective
// 1/2 G'(K kron I)G - y'G + eps sum_i N_i, constraint sum_i G_i = 0, and per loss norm:
//   q = 2:   N_i = sqrt(||G_i||^2 + delta^2), ||G_i||^2 <= C^2 (delta = 1e-8 (C + 1): the exact
//            epigraph ||G_i||^2 <= t_i^2 is degenerate at G_i = t_i = 0 and made Ipopt report
//            "infeasible"; the smoothing moves the optimum by at most eps l delta in value)
//   q = 1:   N_i = sum_k a_ik, -a_ik <= G_ik <= a_ik, sum_k a_ik <= C
//   q = inf: N_i = t_i, -t_i <= G_ik <= t_i, 0 <= t_i <= C
// The objective reported is the exact dual objective of the Gamma found.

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
