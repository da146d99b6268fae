#pragma once
// The SMO subproblem of one pair (i, j): with u = G_i + delta and s = G_i + G_j,
//
//   minimize  eta/2 ||u - c||^2 + eps ||u||_q + eps ||s - u||_q
//   s.t.      ||u||_q <= C,  ||s - u||_q <= C,
//
// where eta = K_ii + K_jj - 2 K_ij and c = G_i - (g_i - g_j) / eta. Private to the solver.

#include "rigdrive/svr/norm.hpp"

#include <Eigen/Core>

#include <vector>

namespace rigdrive::svr::detail {

struct PairProblem {
  const double* c;
  const double* s;
  const double* start;  // the current G_i: feasible
  Eigen::Index d;
  double eta, epsilon, C;
  LossNorm loss_norm;
};

// Writes the minimizer to u. d = 1 is solved in closed form (a convex piecewise quadratic on an
// interval); p = 2 in the plane of c and s (pair_plane.hpp), for any d; p = 1 and infinity by
// solve_pair_by_splitting. The result is then made feasible (up to rounding, or as far out as the
// start already was) and never worse than the start.
// Returns the decrease of the objective from the start (>= 0).
double solve_pair(const PairProblem& problem, double* u);

// d > 1: the Dykstra-like proximal algorithm of Bauschke and Combettes (2008), which converges
// to the exact minimizer because both terms have closed-form proximal maps, iterated from c to
// 1e-13 relative or 5000 iterations (where its iterates stall on a face, the iterations they
// would take there are taken at once). Any p; solve_pair uses it for p = 1 and infinity, the
// tests hold it against the plane solver for p = 2. The result satisfies ||x||_q <= C, not
// necessarily the partner's ball.
std::vector<double> solve_pair_by_splitting(const PairProblem& problem);

// The subproblem's objective (for the tests).
double pair_objective(const PairProblem& problem, const double* u);

// pair_objective(start) - pair_objective(u), the descent safeguard's measure, without taking the
// difference of the two: a pair of nearly equal inputs has eta at the floor kTau, |c| ~ 1e11 and
// an objective ~1e9 whose rounding (1e-6) exceeds any true decrease, so the difference took a
// step back and forth as a gain of one rounding unit each time (a cycle the stall guard stopped).
double pair_decrease(const PairProblem& problem, const double* u);

}  // namespace rigdrive::svr::detail
