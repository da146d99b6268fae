#pragma once
// How fast the dual objective falls when one row moves, to first order: the rates the working-set
// selections compare (a pair (i, j) can descend along u exactly when row i's rate up along u beats
// row j's rate down), and LIBSVM's bias estimate made of them. Private to the SMO solver.

#include "smo_state.hpp"

#include <Eigen/Core>

namespace rigdrive::svr::detail {

// up[k]: how fast F falls per unit of G_i += t e_k (negated rate), -inf if that move leaves the
// ball; dn[k]: the rate of G_i -= t e_k, +inf if infeasible. A pair (i, j) can descend along e_k
// exactly when up_k(i) > dn_k(j). For d = 1 these are LIBSVM's -y grad f over I_up and I_low.
void axis_rates(const SmoState& s, Index i, double* up, double* dn);

// The same along a unit direction `dir` (d entries).
void direction_rates(const SmoState& s, Index i, const double* dir, double& up, double& dn);

// b from the optimality conditions: per output k, the average over free rows whose condition
// fixes b_k (up = dn), as LIBSVM does for d = 1; else the middle of the feasible interval.
Eigen::VectorXd per_output_bias(const SmoState& s);

}  // namespace rigdrive::svr::detail
