#pragma once
// The optimality condition of row i, seen from the bias: row i is optimal for a bias b exactly
// when b lies in the convex set
//   S_i = { b : -(g_i + b) in eps d||G_i||_q + N_{||.||_q <= C}(G_i) },
// a p-ball around -g_i when G_i = 0, a point or a face when 0 < ||G_i||_q < C, a ray or a cone
// on the ball. The dual is optimal iff one b lies in every S_i. Pairwise moves can stall where
// the S_i meet pairwise but not all together (Helly), so for d > 1 the solver's final phase
// steers by the distance of its bias estimate from each S_i. Private to the solver.

#include "rigdrive/svr/norm.hpp"

#include <Eigen/Core>

namespace rigdrive::svr::detail {

// Writes the Euclidean projection of b onto S_i to out (d entries); returns the distance.
// `at_ball` says whether ||G_i||_q = C (the solver's own rounding rule decides).
double project_on_bias_set(const double* G, const double* g, const double* b, Eigen::Index d, double epsilon,
                           bool at_ball, LossNorm p, double* out);

}  // namespace rigdrive::svr::detail
