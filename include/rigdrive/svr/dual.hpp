#pragma once
// The dual of vector-valued SVR, as both solvers (SMO and the Ipopt reference) see it:
//
//   minimize  F(G) = 1/2 sum_ij k(x_i, x_j) G_i.G_j - sum_i y_i.G_i + eps sum_i ||G_i||_q
//   s.t.      sum_i G_i = 0,   ||G_i||_q <= C,
//
// i.e. the paper's dual [D] with the sign flipped (LIBSVM reports the same minimized value as
// "obj" for d = 1). G is l x d (Gamma_i in row i), inputs are already standardized.

#include "rigdrive/svr/kernel.hpp"
#include "rigdrive/svr/norm.hpp"

#include <Eigen/Core>

namespace rigdrive::svr {

struct DualProblem {
  Eigen::MatrixXd inputs;   // l x n (standardized)
  Eigen::MatrixXd targets;  // l x d
  Kernel kernel;            // resolved
  double C = 1.0;
  double epsilon = 0.1;
  LossNorm loss_norm = LossNorm::two;

  Eigen::Index size() const { return inputs.rows(); }
  Eigen::Index outputs() const { return targets.cols(); }
  // Throws std::invalid_argument on C <= 0, eps < 0, NaN/Inf, empty or mismatched sets.
  void validate() const;
};

// F(G) computed from scratch with all kernel values (O(l^2 n): for tests and small sets).
double dual_objective(const DualProblem& problem, const Eigen::Ref<const Eigen::MatrixXd>& gamma);

// How far G is from optimal, measured independently of any solver's bookkeeping: the gradient
// g_i = sum_j k_ij G_j - y_i is recomputed from scratch, and for the given bias b the residual of
// the optimality condition  -(g_i + b) in eps d||G_i||_q + N_{||.||_q <= C}(G_i)  is returned as
// the largest distance (2-norm) of b from the set of biases that row i allows, over all rows.
// Also checks feasibility: returns +inf if sum G_i != 0 or a ||G_i||_q > C beyond 1e-9 C.
double optimality_residual(const DualProblem& problem, const Eigen::Ref<const Eigen::MatrixXd>& gamma,
                           const Eigen::Ref<const Eigen::VectorXd>& bias);

}  // namespace rigdrive::svr
