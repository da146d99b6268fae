#pragma once
// Sequential minimal optimization for the vector-valued SVR dual (dual.hpp).
//
// Each step moves one pair: G_i += delta, G_j -= delta with delta in R^d, which keeps
// sum G_i = 0, and solves that d-dimensional subproblem (a quadratic plus two eps-norm terms under
// two norm balls) to tolerance. What LIBSVM does for d = 1 is here for every d: the gradient
// g = K G - y kept up to date, second-order working-set selection (Fan, Chen and Lin 2005),
// shrinking with a final un-shrink and re-check, an LRU cache of kernel rows sized in MB, and a
// stopping rule stated as an optimality gap. For d = 1 the gap is exactly LIBSVM's
// m(alpha) - M(alpha), so the same tolerance means the same thing.
//
// For d > 1 the working set is first chosen along the coordinate directions (cheap, and LIBSVM's
// rule on each output); once that gap closes, a final phase measures the true optimality gap
// 2 max_i dist(b, S_i) of the bias estimate b from each row's optimality set S_i (the sets can
// meet pairwise without a common point, which no per-direction test sees) and steers the pairs
// by it. The step itself is never restricted to a direction.
//
// KNOWN LIMITATION (d > 1): the final phase can stall (no pair improves) before the gap reaches
// the tolerance; the result then says converged = false with the gap reached. Seen for p = 1 and
// p = infinity on small sets, and for p = 2 on the 40-input benchmark (gap 2.3 at tol 1e-3) and
// some warm starts; on the p = 2 test sets (l = 120, d = 2, 3) it converges and matches Ipopt.
// Multi-row steps or a better bias estimate are the likely fix.

#include "rigdrive/svr/dual.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <functional>

namespace rigdrive::svr {

struct SmoProgress {
  std::int64_t iterations = 0;
  double gap = 0;              // current optimality gap (active set)
  Eigen::Index active = 0;     // rows not shrunk
  Eigen::Index support_vectors = 0;
};

struct SmoOptions {
  double tolerance = 1e-3;       // stop when the optimality gap is below this (LIBSVM's -e)
  double cache_mb = 100.0;       // kernel-row cache; memory is bounded by it, not by l^2
  bool shrinking = true;
  std::int64_t max_iterations = 10'000'000;
  // Called every `progress_every` iterations; return false to stop early (result not converged).
  std::function<bool(const SmoProgress&)> progress;
  std::int64_t progress_every = 1000;
  // Warm start: a feasible G (rows <= l; missing rows are zero), e.g. the solution on a smaller set.
  Eigen::MatrixXd initial_gamma;
};

struct SmoResult {
  Eigen::MatrixXd gamma;       // l x d
  Eigen::VectorXd bias;        // d, from the free support vectors
  double dual_objective = 0;   // F(G), the minimized form (LIBSVM's obj)
  double gap = 0;              // final optimality gap
  std::int64_t iterations = 0;
  bool converged = false;
  Eigen::Index support_vectors = 0;
  Eigen::Index bounded_support_vectors = 0;  // ||G_i||_q = C
};

SmoResult solve_smo(const DualProblem& problem, const SmoOptions& options = {});

}  // namespace rigdrive::svr
