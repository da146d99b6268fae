#include "pair_step.hpp"

#include "pair_plane.hpp"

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

// Dykstra's iteration is block coordinate descent on the dual (pp, qq), so it may continue from
// any dual point. Where x and y stay put while apart (x on the kink at 0 of a row 2e-5 from zero,
// y on the ball of its partner: linear kernel, d = 2, p = 2 when this iteration still solved
// p = 2; the kink at 0 and the faces of p = 1 and infinity are the same kind), each iteration only adds e = x - y to pp
// and takes it from qq, 1e-5 at a time, for the ~10^4 iterations until a prox leaves its face:
// the 5000 ran out and the pair step returned nothing. Those iterations are taken at once: the
// largest k (doubling, then bisection) for which both proxes still give x and y.
void skip_drift(const PairProblem& p, double lambda, double scale, const std::vector<double>& x,
                const std::vector<double>& y, std::vector<double>& pp, std::vector<double>& qq) {
  const Eigen::Index d = p.d;
  std::vector<double> t(static_cast<std::size_t>(d)), w(t.size());
  auto still = [&](double k) {  // do the proxes give x and y after k more such iterations?
    for (Eigen::Index i = 0; i < d; ++i) t[i] = p.s[i] - (x[i] + pp[i] + (k - 1) * (x[i] - y[i]));
    prox_dual_norm_ball(t.data(), d, lambda, p.C, p.loss_norm, w.data());
    for (Eigen::Index i = 0; i < d; ++i)
      if (std::abs(p.s[i] - w[i] - y[i]) > scale) return false;
    for (Eigen::Index i = 0; i < d; ++i) t[i] = y[i] + qq[i] - (k - 1) * (x[i] - y[i]);
    prox_dual_norm_ball(t.data(), d, lambda, p.C, p.loss_norm, w.data());
    for (Eigen::Index i = 0; i < d; ++i)
      if (std::abs(w[i] - x[i]) > scale) return false;
    return true;
  };
  double lo = 1, hi = 2;
  while (hi < 1e9 && still(hi)) {
    lo = hi;
    hi *= 2;
  }
  for (int it = 0; it < 40 && hi - lo > 1; ++it) {
    const double mid = std::floor(0.5 * (lo + hi));
    (still(mid) ? lo : hi) = mid;
  }
  const double k = lo - 1;  // the last of them is left to the iteration itself
  for (Eigen::Index i = 0; i < d; ++i) {
    pp[i] += k * (x[i] - y[i]);
    qq[i] -= k * (x[i] - y[i]);
  }
}

// dual_norm(s - u): the partner's part of the pair's epsilon term.
double partner_norm(const PairProblem& p, const double* u) {
  std::array<double, 64> v{};
  std::vector<double> big;
  double* rest = v.data();
  if (p.d > 64) {
    big.resize(static_cast<std::size_t>(p.d));
    rest = big.data();
  }
  for (Eigen::Index k = 0; k < p.d; ++k) rest[k] = p.s[k] - u[k];
  return dual_norm(rest, p.d, p.loss_norm);
}

}  // namespace

double pair_objective(const PairProblem& p, const double* u) {
  double q = 0;
  for (Eigen::Index k = 0; k < p.d; ++k) q += (u[k] - p.c[k]) * (u[k] - p.c[k]);
  return 0.5 * p.eta * q + p.epsilon * (dual_norm(u, p.d, p.loss_norm) + partner_norm(p, u));
}

double pair_decrease(const PairProblem& p, const double* u) {
  double quad = 0, lin = 0;
  for (Eigen::Index k = 0; k < p.d; ++k) {
    const double delta = u[k] - p.start[k];
    quad += delta * delta;
    lin += delta * (p.eta * (p.start[k] - p.c[k]));  // eta (start - c) = g_i - g_j
  }
  const double norms = (dual_norm(p.start, p.d, p.loss_norm) - dual_norm(u, p.d, p.loss_norm)) +
                       (partner_norm(p, p.start) - partner_norm(p, u));
  return p.epsilon * norms - (0.5 * p.eta * quad + lin);
}

std::vector<double> solve_pair_by_splitting(const PairProblem& p) {
  const Eigen::Index d = p.d;
  const double lambda = p.epsilon / p.eta;
  std::vector<double> x(p.c, p.c + d), y(static_cast<std::size_t>(d)), pp(static_cast<std::size_t>(d), 0.0),
      qq(static_cast<std::size_t>(d), 0.0), t(static_cast<std::size_t>(d)), w(static_cast<std::size_t>(d));
  const double scale = 1e-13 * (p.C + max_abs(p.c, d) + max_abs(p.s, d));
  // f(u) = h(u), g(u) = h(s - u), h = eps/eta ||.||_q + ball C:
  //   y = prox_g(x + p), p <- x + p - y, x <- prox_f(y + q), q <- y + q - x.
  std::vector<double> y_last(static_cast<std::size_t>(d), std::numeric_limits<double>::quiet_NaN());
  for (int it = 0; it < 5000; ++it) {
    for (Eigen::Index k = 0; k < d; ++k) t[k] = p.s[k] - (x[k] + pp[k]);
    prox_dual_norm_ball(t.data(), d, lambda, p.C, p.loss_norm, w.data());
    double moved_y = 0;
    for (Eigen::Index k = 0; k < d; ++k) {
      y[k] = p.s[k] - w[k];
      moved_y = std::max(moved_y, std::abs(y[k] - y_last[k]));
      y_last[k] = y[k];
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
    if (change <= scale && moved_y <= scale) skip_drift(p, lambda, scale, x, y, pp, qq);
  }
  return x;
}

double solve_pair(const PairProblem& p, double* u) {
  if (p.d == 1) return solve_scalar(p, u);
  const Eigen::Index d = p.d;
  std::vector<double> x(static_cast<std::size_t>(d)), t(x.size());
  // p = 2 in the plane of c and s, exactly: the iteration below crawls on every pair whose lens
  // has a thin corner, e.g. two rows on their balls nearly antiparallel (|s| = 2e-3 C). 1800
  // steps of one l = 4000, d = 2 training ran out its 5000 iterations, up to 1.5e-6 short of the
  // minimum (the commit that made this change has the trainings' steps and times).
  if (p.loss_norm == LossNorm::two && solve_pair_in_plane(p, x.data())) {
    // Exact up to rounding, which may leave it 1e-16 outside its own ball.
    const double xn = dual_norm(x.data(), d, LossNorm::two);
    if (xn > p.C)
      for (double& v : x) v *= p.C / xn;
  } else {
    x = solve_pair_by_splitting(p);
  }
  // x satisfies ||x||_q <= C exactly; pull it toward the feasible start until ||s - x||_q <= C too.
  // Up to rounding: G_j itself may sit 1e-16 outside its ball, and an exact test then failed at
  // the start too, so the bisection shrank every such step to ~1e-9 of the way (l = 10000, d = 2:
  // thousands of steps that moved nothing). 1e-12 relative is the solver's rounding, not a gain.
  // Nor outside by more than the start itself: G_j had drifted 1.0000000000010 C out (linear
  // kernel, d = 2), every point near the start failed the test, and the step was nothing where
  // the lens allowed a decrease of 5e-4.
  for (Eigen::Index k = 0; k < d; ++k) t[k] = p.s[k] - p.start[k];
  const double allowed = std::max(p.C * (1 + 1e-12), dual_norm(t.data(), d, p.loss_norm));
  auto second_ok = [&](const std::vector<double>& cand) {
    for (Eigen::Index k = 0; k < d; ++k) t[k] = p.s[k] - cand[k];
    return dual_norm(t.data(), d, p.loss_norm) <= allowed;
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
  const double gain = pair_decrease(p, x.data());
  if (gain >= 0) {
    std::copy(x.begin(), x.end(), u);
    return gain;
  }
  std::copy(p.start, p.start + d, u);
  return 0.0;
}

}  // namespace rigdrive::svr::detail
