#include "bias_set.hpp"
#include "simplex.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace rigdrive::svr::detail {
namespace {

double sign(double x) { return x > 0 ? 1.0 : (x < 0 ? -1.0 : 0.0); }


// The point of -g - t F nearest to b, F the face of d||.||_q at G != 0 (polyhedral q only).
double nearest_on_scaled_face(const double* G, const double* g, const double* b, Eigen::Index d, double t,
                              LossNorm p, double* out) {
  double dist2 = 0;
  if (p == LossNorm::infinity) {  // q = 1: fixed where G_k != 0, [-t, t] where G_k = 0
    for (Eigen::Index k = 0; k < d; ++k) {
      out[k] = G[k] != 0 ? -g[k] - t * sign(G[k]) : std::clamp(b[k], -g[k] - t, -g[k] + t);
      dist2 += (b[k] - out[k]) * (b[k] - out[k]);
    }
    return dist2;
  }
  // q = inf: z on the maximal coordinates M with the signs of G, sum_M s_k z_k = 1, zero elsewhere.
  double n = 0;
  for (Eigen::Index k = 0; k < d; ++k) n = std::max(n, std::abs(G[k]));
  // Called ~100 times per row and selection in the solver's final phase: no allocation.
  thread_local std::vector<double> face, sorted;
  thread_local std::vector<Eigen::Index> idx;
  face.clear();
  idx.clear();
  for (Eigen::Index k = 0; k < d; ++k) {
    if (std::abs(G[k]) >= n * (1 - 1e-14)) {
      idx.push_back(k);
      face.push_back(sign(G[k]) * (-(g[k] + b[k])) / t);  // w = -(g + b), want t z close to w
    } else {
      out[k] = -g[k];
    }
  }
  project_simplex_in_place(face, sorted);
  for (std::size_t m = 0; m < idx.size(); ++m) out[idx[m]] = -g[idx[m]] - t * sign(G[idx[m]]) * face[m];
  for (Eigen::Index k = 0; k < d; ++k) dist2 += (b[k] - out[k]) * (b[k] - out[k]);
  return dist2;
}

}  // namespace

double project_on_bias_set(const double* G, const double* g, const double* b, Eigen::Index d, double epsilon,
                           bool at_ball, LossNorm p, double* out) {
  const double nrm = dual_norm(G, d, p);
  thread_local std::vector<double> v, u;
  v.resize(static_cast<std::size_t>(d));
  u.resize(v.size());
  for (Eigen::Index k = 0; k < d; ++k) v[k] = b[k] + g[k];  // b - (-g)
  double dist2 = 0;
  if (nrm == 0) {
    // -g + eps B_p; by Moreau, v - P_{eps B_p}(v) = prox_{eps ||.||_q}(v).
    prox_dual_norm_ball(v.data(), d, epsilon, std::numeric_limits<double>::infinity(), p, u.data());
    for (Eigen::Index k = 0; k < d; ++k) {
      out[k] = b[k] - u[k];
      dist2 += u[k] * u[k];
    }
    return std::sqrt(dist2);
  }
  if (p == LossNorm::two) {
    // Point -g - eps n (free) or ray -g - t n, t >= eps (on the ball), n = G / ||G||.
    double vn = 0;
    for (Eigen::Index k = 0; k < d; ++k) vn += v[k] * G[k] / nrm;
    const double t = at_ball ? std::max(epsilon, -vn) : epsilon;
    for (Eigen::Index k = 0; k < d; ++k) {
      out[k] = -g[k] - t * G[k] / nrm;
      dist2 += (b[k] - out[k]) * (b[k] - out[k]);
    }
    return std::sqrt(dist2);
  }
  if (!at_ball) return std::sqrt(nearest_on_scaled_face(G, g, b, d, epsilon, p, out));
  // On the ball: t >= eps free; the distance is convex in t, golden-section search.
  double l1 = 0;
  for (Eigen::Index k = 0; k < d; ++k) l1 += std::abs(v[k]);
  double lo = epsilon, hi = epsilon + 2.0 * (l1 + 1.0);
  const double phi = 0.5 * (std::sqrt(5.0) - 1.0);
  double a = hi - phi * (hi - lo), c = lo + phi * (hi - lo);
  double fa = nearest_on_scaled_face(G, g, b, d, a, p, out);
  double fc = nearest_on_scaled_face(G, g, b, d, c, p, out);
  for (int it = 0; it < 52; ++it) {  // 0.618^52 ~ 1e-11 of the bracket: far below any tolerance
    if (fa < fc) {
      hi = c; c = a; fc = fa; a = hi - phi * (hi - lo);
      fa = nearest_on_scaled_face(G, g, b, d, a, p, out);
    } else {
      lo = a; a = c; fa = fc; c = lo + phi * (hi - lo);
      fc = nearest_on_scaled_face(G, g, b, d, c, p, out);
    }
  }
  const double at_eps = nearest_on_scaled_face(G, g, b, d, epsilon, p, u.data());
  const double best_t = 0.5 * (lo + hi);
  const double mid = nearest_on_scaled_face(G, g, b, d, best_t, p, out);
  if (at_eps <= mid) {
    std::copy(u.begin(), u.end(), out);
    return std::sqrt(at_eps);
  }
  return std::sqrt(mid);
}

}  // namespace rigdrive::svr::detail
