#pragma once
// The directions a row on its ball can move in, for the polyhedral dual norms. The solver's final
// phase steers the worst row along pi_i - b (bias_set.hpp); on the ball that direction is tangent
// only up to the rounding of pi_i, and a stray component of 1e-16 / dist(b, S_i) where G_i sits on
// its face is already 1e-12 at a distance of 1e-4: the first-order test (1e-12) then calls the
// move infeasible and the row finds no partner. Private to the solver; p = 2 has its own
// (SphereSelection::make_tangent).

#include "rigdrive/svr/norm.hpp"

#include <Eigen/Core>

namespace rigdrive::svr::detail {

// Replaces dir (d entries) by its Euclidean projection on the tangent cone of the ball
// { ||.||_q <= ||G||_q } at G != 0, p = 1 (q = inf) or p = infinity (q = 1), scaled to unit length.
// Returns false when nothing of it is left (the direction points straight out of the ball).
bool project_on_tangent_cone(const double* G, Eigen::Index d, LossNorm p, double* dir);

}  // namespace rigdrive::svr::detail
