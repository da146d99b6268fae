#pragma once
// Sequential minimal optimization for the vector-valued SVR dual (dual.hpp), LIBSVM's solver
// for every d: the gradient g = K G - y kept up to date, a working pair chosen by a second-order
// rule, shrinking, an LRU cache of kernel rows sized in MB, and a stopping rule stated as an
// optimality gap. Each step moves one pair, G_i += delta, G_j -= delta with delta in R^d (so
// sum_i G_i = 0 holds), to the exact minimum of its d-dimensional subproblem.
//
// For d = 1 it is LIBSVM's algorithm and its gap LIBSVM's m(alpha) - M(alpha): the same tolerance
// means the same thing. For d > 1 no per-direction test sees every violation (the rows' optimality
// sets can meet pairwise without a common point), so the pairs are steered by a bias estimate b
// and the gap is 2 max_i dist(b, S_i), zero exactly at an optimum (src/svr/bias_steering.hpp).
// p = 2 converges by a proved partner bound; p = 1 and infinity are tested against Ipopt. A final
// phase that crawls stops after 20 l + 1000 steps without a 0.1 % gain, converged = false (the
// linear kernel with d = 2 and more than 1000 rows, beyond Newton's finish).
//
// The pieces, in src/svr: smo.cpp (the run), smo_state, working_set (coordinate_, sphere_ and
// polyhedral_selection), smo_step, shrinking, newton_finish. Speed: docs/performance.md.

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
  Eigen::VectorXd bias;        // d: for d > 1 the b that `gap` was measured from
  double dual_objective = 0;   // F(G), the minimized form (LIBSVM's obj)
  double gap = 0;              // final optimality gap
  std::int64_t iterations = 0;
  std::int64_t final_phase_iterations = 0;  // d > 1: of `iterations`, those steered by the bias
  std::int64_t newton_finishes = 0;  // p = 2, d > 1: Newton finishes (sphere_newton.hpp) taken
  bool converged = false;
  Eigen::Index support_vectors = 0;
  Eigen::Index bounded_support_vectors = 0;  // ||G_i||_q = C
  std::int64_t kernel_rows = 0;  // kernel rows computed (cache misses, the warm start's included)
};

SmoResult solve_smo(const DualProblem& problem, const SmoOptions& options = {});

}  // namespace rigdrive::svr
