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

#include <algorithm>

namespace rigdrive::svr::detail {

// Writes the Euclidean projection of b onto S_i to out (d entries); returns the distance.
// `at_ball` says whether ||G_i||_q = C (the solver's own rounding rule decides).
double project_on_bias_set(const double* G, const double* g, const double* b, Eigen::Index d, double epsilon,
                           bool at_ball, LossNorm p, double* out);

// min over s, t >= 0 of || delta + s u - t v ||^2, the squared distance between the rays
// a + s u and b + t v with delta = a - b, u and v unit, given dd = |delta|^2, p = delta . u,
// r = delta . v, c = u . v; has_u / has_v false for a set that is only its base point. The
// quadratic is convex on the quadrant: its minimum is the stationary point when that is
// feasible, else on an edge.
inline double min_ray_gap2(double dd, double p, double r, double c, bool has_u, bool has_v) {
  auto q = [&](double s, double t) { return dd + s * s + t * t + 2 * s * p - 2 * t * r - 2 * s * t * c; };
  double best = dd;
  if (has_u && p < 0) best = std::min(best, q(-p, 0.0));
  if (has_v && r > 0) best = std::min(best, q(0.0, r));
  if (has_u && has_v) {
    const double det = 1 - c * c;
    if (det > 1e-12) {
      const double s = (-p + c * r) / det, t = (r - c * p) / det;
      if (s >= 0 && t >= 0) best = std::min(best, q(s, t));
    }
  }
  return std::max(best, 0.0);
}

}  // namespace rigdrive::svr::detail
