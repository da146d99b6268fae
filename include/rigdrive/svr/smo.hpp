#pragma once
// Sequential minimal optimization for the vector-valued SVR dual (dual.hpp).
//
// Each step moves one pair: G_i += delta, G_j -= delta with delta in R^d, which keeps
// sum G_i = 0, and solves that d-dimensional subproblem (a quadratic plus two eps-norm terms under
// two norm balls) to tolerance. What LIBSVM does for d = 1 is here for every d: the gradient
// g = K G - y kept up to date, second-order working-set selection (Fan, Chen and Lin 2005),
// shrinking with a final un-shrink and re-check (d = 1, and the coordinate phase of p = 1 and
// infinity: for p = 2 a row on its ball is never settled, see below), an LRU cache of kernel rows sized in MB, and a
// stopping rule stated as an optimality gap. For d = 1 the gap is exactly LIBSVM's
// m(alpha) - M(alpha), so the same tolerance means the same thing.
//
// For d > 1 the working set is steered by the bias. With b an estimate (the mean of the free
// rows' points), the row farthest from b in the sense of its optimality set S_i is the first of
// the pair; the true optimality gap is 2 max_i dist(b, S_i) (the sets can meet pairwise without a
// common point, which no per-direction test sees). For p = 2 the sets have closed forms (a ball,
// a point, a ray), the partner is the row whose set is farthest from S_i for its curvature,
// dist(S_i, S_j)^2 / eta (LIBSVM's rule for d = 1), and the distances are measured inside the
// gradient update, one pass per step. For p = 1 and infinity a coordinate phase (LIBSVM's rule on
// each output) comes first and the final phase projects every row on its set (closed forms, also
// on the ball). There the sets are faces and boxes, and the per-output averages of bias() can sit
// twice as far from the worst set as need be, so b is the one that minimises the gap (an
// ellipsoid method in d variables, src/svr/gap_bias.hpp): from the start of the final phase for
// p = infinity, when bias() finds no pair or stalls for p = 1. When the worst rows have no
// partner along their own steepest directions, the pair whose sets lie farthest apart is taken
// (alternating projections). The step itself is never restricted to a direction.
//
// The bias phase keeps rows exact: rows within 1e-12 C of zero are zero and rows within 1e-9 C of
// the ball are on it (rounding residues there made spurious optimality sets and stalled it), a
// pair of rows on their balls gets the gain of the step their lens allows, and a pair whose step
// cannot move is set aside for the next one. For p = 2 the worst row always has a partner
// violating by at least its distance, so the gap does reach the tolerance (tested against Ipopt
// for d = 2, 3, 4 with the RBF and polynomial kernels).
//
// Speed (bench_svr_smo, l = 10000, 40 inputs, CPU time in one run): d = 1 2.0x LIBSVM; one
// VV-SVR 1.8x two LIBSVM models for d = 2 (1.5x .. 2.0x across runs) and 2.5x four for d = 4
// (2.5x .. 3.0x). For
// d = 2 a VV-SVR with p = 2 still needs 1.4 times the iterations of the two models together
// (d = 4: 0.6 times), because a row on its ball is settled only once its Gamma is parallel to its
// residual, where for d = 1 it is simply set aside (shrunk); each of its steps is cheaper.
//
// For p = 1 and infinity no partner bound is proved; tested against Ipopt for d = 2, 3 on three
// data sets each (before the gap-minimising b they stopped at 1.1 .. 1.4 x the tolerance, one at
// 58 x).
//
// Where no row is free (p = 2; the linear kernel, every row on its ball) b is taken where the
// bound rows' rays meet and improved to the gap-minimising b once the scan's pair is weak (tested
// against Ipopt for d = 2, 3 with the linear kernel).
//
// Where p = 2 pair steps crawl (no 0.1 % gain of the gap in 2 l + 100 steps), the bias phase tries
// Newton's method on the optimality conditions of the structure its steps have reached (which
// rows are on their balls, free or zero: sphere_newton.hpp), dense in the bound rows' angles and
// the free rows' entries, for up to 1000 such unknowns. The linear kernel with d = 2 needs it:
// two rows on their balls cannot turn together, so pair steps chase a row in and out of its ball
// (one data set of 120 stalled at a gap of 0.08 .. 0.17, l = 1000 ones at 2e-3 .. 1e-2; Newton
// takes them to 1e-9 .. 1e-10 in two or three iterations). A finish that fails leaves the state
// as it was.
//
// KNOWN LIMITATION (d > 1): beyond those 1000 unknowns (the linear kernel, d = 2, l > 1000) a
// crawl is stopped by the stall guard (no 0.1 % gain in 20 l + 1000 steps), converged = false
// (none of the sets tried, l = 3000 included, was).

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
};

SmoResult solve_smo(const DualProblem& problem, const SmoOptions& options = {});

}  // namespace rigdrive::svr
