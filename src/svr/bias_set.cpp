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

// On the ball S_i = { -g - t F : t >= eps }, F the face of d||.||_q at G; the squared distance
// of b from -g - t F is convex in t and piecewise quadratic, and its minimiser over t >= eps has a
// closed form. (A golden-section search in t left pi_i 1e-12 off, enough to tilt the
// steering direction out of the ball by 1e-8; see tangent_cone.hpp.) With w = -(g + b):
//  - q = inf: t F = { v on the maximal coordinates M, s_k v_k >= 0, sum s_k v_k = t }, so the
//    best t is the sum of the positive parts of s_k w_k over M (the projection on the orthant
//    when that sum reaches eps), else eps;
//  - q = 1: v_k = t s_k where G_k != 0 (the set P), |v_k| <= t elsewhere (Z); the derivative
//    vanishes where t (|P| + m) = sum_P s_k w_k + (the m largest |w_k| of Z that exceed t).
double nearest_scale(const double* G, const double* g, const double* b, Eigen::Index d, double epsilon, LossNorm p) {
  if (p == LossNorm::one) {
    double n = 0;
    for (Eigen::Index k = 0; k < d; ++k) n = std::max(n, std::abs(G[k]));
    double t = 0;
    for (Eigen::Index k = 0; k < d; ++k)
      if (std::abs(G[k]) >= n * (1 - 1e-14)) t += std::max(-sign(G[k]) * (g[k] + b[k]), 0.0);
    return std::max(t, epsilon);
  }
  thread_local std::vector<double> off;
  off.clear();
  double on = 0, support = 0;
  for (Eigen::Index k = 0; k < d; ++k) {
    if (G[k] != 0) {
      on += -sign(G[k]) * (g[k] + b[k]);
      support += 1;
    } else {
      off.push_back(std::abs(g[k] + b[k]));
    }
  }
  std::sort(off.begin(), off.end(), std::greater<>());
  double t = 0, sum = 0;
  for (std::size_t m = 0; m <= off.size(); ++m) {
    t = (on + sum) / (support + static_cast<double>(m));
    if (t >= (m < off.size() ? off[m] : -std::numeric_limits<double>::infinity())) break;
    sum += off[m];
  }
  return std::max(t, epsilon);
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
  return std::sqrt(nearest_on_scaled_face(G, g, b, d, nearest_scale(G, g, b, d, epsilon, p), p, out));
}

}  // namespace rigdrive::svr::detail
