#include "pair_step.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <vector>

namespace rigdrive::svr::detail {
namespace {

double solve_scalar(const PairProblem& p, double* u) {
  const double c = p.c[0], s = p.s[0];
  const double lo = std::max(-p.C, s - p.C), hi = std::min(p.C, s + p.C);
  // Break points of |u| + |s - u| inside [lo, hi], sorted: the objective is one quadratic on each
  // piece, minimized by clipping its vertex to the piece.
  std::array<double, 4> pts{lo, 0.0, s, hi};
  std::sort(pts.begin() + 1, pts.begin() + 3);
  double best_u = p.start[0];
  const double at_start = pair_objective(p, &best_u);
  double best = at_start;
  for (int k = 0; k < 3; ++k) {
    const double a = std::max(lo, std::min(pts[static_cast<std::size_t>(k)], hi));
    const double b = std::max(lo, std::min(pts[static_cast<std::size_t>(k + 1)], hi));
    if (b < a) continue;
    const double mid = 0.5 * (a + b);
    const double slope = p.epsilon * ((mid > 0) - (mid < 0)) - p.epsilon * ((s - mid > 0) - (s - mid < 0));
    const double v = std::clamp(c - slope / p.eta, a, b);
    const double f = pair_objective(p, &v);
    if (f < best) {
      best = f;
      best_u = v;
    }
  }
  u[0] = best_u;
  return at_start - best;
}

double max_abs(const double* v, Eigen::Index d) {
  double m = 0;
  for (Eigen::Index k = 0; k < d; ++k) m = std::max(m, std::abs(v[k]));
  return m;
}

}  // namespace

double pair_objective(const PairProblem& p, const double* u) {
  double q = 0;
  std::array<double, 64> v{};
  std::vector<double> big;
  double* rest = v.data();
  if (p.d > 64) {
    big.resize(static_cast<std::size_t>(p.d));
    rest = big.data();
  }
  for (Eigen::Index k = 0; k < p.d; ++k) {
    q += (u[k] - p.c[k]) * (u[k] - p.c[k]);
    rest[k] = p.s[k] - u[k];
  }
  return 0.5 * p.eta * q + p.epsilon * (dual_norm(u, p.d, p.loss_norm) + dual_norm(rest, p.d, p.loss_norm));
}

double solve_pair(const PairProblem& p, double* u) {
  if (p.d == 1) return solve_scalar(p, u);
  const Eigen::Index d = p.d;
  const double lambda = p.epsilon / p.eta;
  std::vector<double> x(p.c, p.c + d), y(static_cast<std::size_t>(d)), pp(static_cast<std::size_t>(d), 0.0),
      qq(static_cast<std::size_t>(d), 0.0), t(static_cast<std::size_t>(d)), w(static_cast<std::size_t>(d));
  const double scale = 1e-13 * (p.C + max_abs(p.c, d) + max_abs(p.s, d));
  // f(u) = h(u), g(u) = h(s - u), h = eps/eta ||.||_q + ball C:
  //   y = prox_g(x + p), p <- x + p - y, x <- prox_f(y + q), q <- y + q - x.
  for (int it = 0; it < 5000; ++it) {
    for (Eigen::Index k = 0; k < d; ++k) t[k] = p.s[k] - (x[k] + pp[k]);
    prox_dual_norm_ball(t.data(), d, lambda, p.C, p.loss_norm, w.data());
    for (Eigen::Index k = 0; k < d; ++k) {
      y[k] = p.s[k] - w[k];
      pp[k] = x[k] + pp[k] - y[k];
      t[k] = y[k] + qq[k];
    }
    double change = 0, split = 0;
    prox_dual_norm_ball(t.data(), d, lambda, p.C, p.loss_norm, w.data());
    for (Eigen::Index k = 0; k < d; ++k) {
      change = std::max(change, std::abs(w[k] - x[k]));
      split = std::max(split, std::abs(w[k] - y[k]));
      x[k] = w[k];
      qq[k] = y[k] + qq[k] - x[k];
    }
    if (change <= scale && split <= scale) break;
  }
  // x satisfies ||x||_q <= C exactly; pull it toward the feasible start until ||s - x||_q <= C too.
  // Up to rounding: G_j itself may sit 1e-16 outside its ball, and an exact test then failed at
  // the start too, so the bisection shrank every such step to ~1e-9 of the way (l = 10000, d = 2:
  // thousands of steps that moved nothing). 1e-12 relative is the solver's rounding, not a gain.
  auto second_ok = [&](const std::vector<double>& cand) {
    for (Eigen::Index k = 0; k < d; ++k) t[k] = p.s[k] - cand[k];
    return dual_norm(t.data(), d, p.loss_norm) <= p.C * (1 + 1e-12);
  };
  if (!second_ok(x)) {
    double lo = 0, hi = 1;  // fraction of the way from start to x
    std::vector<double> cand(static_cast<std::size_t>(d));
    for (int it = 0; it < 60; ++it) {
      const double mid = 0.5 * (lo + hi);
      for (Eigen::Index k = 0; k < d; ++k) cand[k] = p.start[k] + mid * (x[k] - p.start[k]);
      (second_ok(cand) ? lo : hi) = mid;
    }
    for (Eigen::Index k = 0; k < d; ++k) x[k] = p.start[k] + lo * (x[k] - p.start[k]);
  }
  const double at_start = pair_objective(p, p.start), at_x = pair_objective(p, x.data());
  if (at_x <= at_start) {
    std::copy(x.begin(), x.end(), u);
    return at_start - at_x;
  }
  std::copy(p.start, p.start + d, u);
  return 0.0;
}

}  // namespace rigdrive::svr::detail
