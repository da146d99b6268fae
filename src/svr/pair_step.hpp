#pragma once
// The SMO subproblem of one pair (i, j): with u = G_i + delta and s = G_i + G_j,
//
//   minimize  eta/2 ||u - c||^2 + eps ||u||_q + eps ||s - u||_q
//   s.t.      ||u||_q <= C,  ||s - u||_q <= C,
//
// where eta = K_ii + K_jj - 2 K_ij and c = G_i - (g_i - g_j) / eta. Private to the solver.

#include "rigdrive/svr/norm.hpp"

#include <Eigen/Core>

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
// interval); d > 1 by the Dykstra-like proximal algorithm of Bauschke and Combettes (2008), which
// converges to the exact minimizer because both terms have closed-form proximal maps, iterated to
// 1e-13 relative (where its iterates stall on a face, the iterations they would take there are
// taken at once); the result is then made feasible (for p = 2 also by projection on the lens,
// the better kept) and never worse than the start.
// Returns the decrease of the objective from the start (>= 0).
double solve_pair(const PairProblem& problem, double* u);

// The subproblem's objective (for the descent safeguard and the tests).
double pair_objective(const PairProblem& problem, const double* u);

}  // namespace rigdrive::svr::detail
