#pragma once
// The p = 2 pair subproblem of pair_step.hpp solved exactly in the plane of c and s.
//
// For p = q = 2 the objective eta/2 ||u - c||^2 + eps ||u|| + eps ||s - u|| and the lens
// ||u|| <= C, ||s - u|| <= C are unchanged by any rotation that fixes c and s, and projecting u
// on span{c, s} shrinks all three distances at once. The minimizer therefore lies in that plane,
// for every d: with u = a e1 + b e2 (e1 along s, e2 along the rest of c) it is a strongly convex
// problem in (a, b), solved as a nested one: for each a the best b is a 1-D root (safeguarded
// Newton), and the outer function of a is convex, its derivative given by the envelope theorem,
// its root found by bisection. No splitting iteration is involved, so the thin corners of the
// lens that make Dykstra's iteration crawl (two rows on their balls, nearly antiparallel or
// nearly parallel) cost nothing extra. Private to the solver.

#include "pair_step.hpp"

namespace rigdrive::svr::detail {

// Writes the minimizer to u (d values); false when the lens is empty (||s|| > 2C beyond
// rounding). Requires problem.loss_norm == two. The result may lie outside a ball by rounding
// (1e-16 relative); the caller makes it feasible.
bool solve_pair_in_plane(const PairProblem& problem, double* u);

}  // namespace rigdrive::svr::detail
