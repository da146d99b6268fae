// The solver's geometry for the polyhedral losses p = 1 and infinity, each piece against an
// independent computation: the projection on a bounded row's optimality set (closed form) against
// a grid search over its parameters, the gap-minimising b (ellipsoid method) against the smallest
// enclosing circle found by enumeration, the tangent cone of the ball against its optimality
// conditions. The pieces are private to the solver; their headers are included from src/.
#include "svr/bias_set.hpp"
#include "svr/gap_bias.hpp"
#include "svr/tangent_cone.hpp"

#include "rigdrive/svr/norm.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

namespace rigdrive::svr {
namespace {

constexpr double kEps = 0.15;

double sign(double x) { return x > 0 ? 1.0 : (x < 0 ? -1.0 : 0.0); }

// dist(b, S) for a row on its ball, S = { -g - v : v in t d||G||_q, t >= eps }, by a grid over t
// (and, for q = inf with two tied maximal coordinates, over the split z of t between them), each
// cell refined around the best point found.
double grid_distance_on_ball(const std::vector<double>& G, const std::vector<double>& g, const std::vector<double>& b,
                             LossNorm p) {
  const std::size_t d = G.size();
  std::vector<std::size_t> top;
  double n = 0;
  for (double x : G) n = std::max(n, std::abs(x));
  for (std::size_t k = 0; k < d; ++k)
    if (std::abs(G[k]) == n) top.push_back(k);
  auto dist2 = [&](double t, double z) {  // z: the first tied coordinate's share (q = inf)
    double s = 0;
    for (std::size_t k = 0; k < d; ++k) {
      double v;
      if (p == LossNorm::infinity) {  // q = 1: v_k = t s_k on the support, |v_k| <= t off it
        const double w = -(g[k] + b[k]);
        v = G[k] != 0 ? t * sign(G[k]) : std::clamp(w, -t, t);
      } else {  // q = inf: t on the maximal coordinates, split z : 1 - z between two ties
        const bool first = k == top[0], second = top.size() > 1 && k == top[1];
        v = first ? t * sign(G[k]) * (top.size() > 1 ? z : 1.0) : (second ? t * sign(G[k]) * (1 - z) : 0.0);
      }
      const double r = b[k] + g[k] + v;
      s += r * r;
    }
    return s;
  };
  // t <= eps + the largest sum of |g_k + b_k| (6 for entries in [-1, 1], d = 3).
  const int nz = top.size() > 1 && p == LossNorm::one ? 100 : 1;
  double best = std::numeric_limits<double>::infinity(), bt = kEps, bz = 0.5;
  for (int it = 0; it <= 8000; ++it) {
    const double t = kEps + 8.0 * it / 8000.0;
    for (int iz = 0; iz <= nz; ++iz) {
      const double z = nz == 1 ? 0.5 : static_cast<double>(iz) / nz;
      const double v = dist2(t, z);
      if (v < best) best = v, bt = t, bz = z;
    }
  }
  for (double step = 1e-2; step > 1e-14; step *= 0.5) {  // pattern search around the best cell
    for (const double dt : {-step, 0.0, step})
      for (const double dz : {-step, 0.0, step}) {
        const double t = std::max(kEps, bt + dt), z = std::clamp(bz + dz, 0.0, 1.0);
        const double v = dist2(t, z);
        if (v < best) best = v, bt = t, bz = z;
      }
  }
  return std::sqrt(best);
}

class OnBallProjection : public ::testing::TestWithParam<LossNorm> {};

// Rows on the ball in d = 2, 3, with the cases that matter: b beyond the start of the ray (t > eps),
// before it (t = eps), zero coordinates (q = 1's intervals), tied maxima (q = inf's faces).
TEST_P(OnBallProjection, DistanceMatchesGridSearch) {
  const LossNorm p = GetParam();
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 60; ++trial) {
    const std::size_t d = trial % 2 == 0 ? 2 : 3;
    std::vector<double> G(d), g(d), b(d), out(d);
    for (std::size_t k = 0; k < d; ++k) {
      G[k] = u(rng);
      g[k] = u(rng);
      b[k] = u(rng);
    }
    if (trial % 3 == 1) G[d - 1] = 0;                    // a zero coordinate
    if (trial % 5 == 2) G[1] = std::copysign(std::abs(G[0]), G[1]);  // tied maximum (q = inf)
    const double dist = detail::project_on_bias_set(G.data(), g.data(), b.data(), static_cast<Eigen::Index>(d), kEps,
                                                    true, p, out.data());
    const double ref = grid_distance_on_ball(G, g, b, p);
    EXPECT_NEAR(dist, ref, 1e-9 * (1 + ref)) << "trial " << trial;
    double back = 0;  // the distance is that of the point written
    for (std::size_t k = 0; k < d; ++k) back += (b[k] - out[k]) * (b[k] - out[k]);
    EXPECT_NEAR(std::sqrt(back), dist, 1e-12);
  }
}

INSTANTIATE_TEST_SUITE_P(PolyhedralNorms, OnBallProjection, ::testing::Values(LossNorm::one, LossNorm::infinity));

// The smallest circle holding every point, by enumeration: the smallest of the circles through two
// points (as diameter) or three (circumscribed) that holds all of them.
double enclosing_radius(const std::vector<std::array<double, 2>>& pts) {
  double best = std::numeric_limits<double>::infinity();
  auto holds = [&](double cx, double cy, double r) {
    for (const auto& q : pts)
      if (std::hypot(q[0] - cx, q[1] - cy) > r * (1 + 1e-12)) return false;
    return true;
  };
  const std::size_t n = pts.size();
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j) {
      const double cx = 0.5 * (pts[i][0] + pts[j][0]), cy = 0.5 * (pts[i][1] + pts[j][1]);
      const double r = 0.5 * std::hypot(pts[i][0] - pts[j][0], pts[i][1] - pts[j][1]);
      if (r < best && holds(cx, cy, r)) best = r;
      for (std::size_t k = j + 1; k < n; ++k) {
        const double ax = pts[i][0], ay = pts[i][1], bx = pts[j][0], by = pts[j][1], qx = pts[k][0], qy = pts[k][1];
        const double den = 2 * (ax * (by - qy) + bx * (qy - ay) + qx * (ay - by));
        if (std::abs(den) < 1e-14) continue;
        const double a2 = ax * ax + ay * ay, b2 = bx * bx + by * by, q2 = qx * qx + qy * qy;
        const double ux = (a2 * (by - qy) + b2 * (qy - ay) + q2 * (ay - by)) / den;
        const double uy = (a2 * (qx - bx) + b2 * (ax - qx) + q2 * (bx - ax)) / den;
        const double rr = std::hypot(ax - ux, ay - uy);
        if (rr < best && holds(ux, uy, rr)) best = rr;
      }
    }
  return best;
}

// Sets that are points: min over b of the largest distance is the smallest enclosing circle.
TEST(GapMinimisingBias, PointsGiveTheSmallestEnclosingCircle) {
  std::mt19937 rng(11);
  std::normal_distribution<double> u(0.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<std::array<double, 2>> pts(12);
    // Around (0.7, 0.8), spread as a gap near tol 1e-4; the enumeration works on the offsets.
    std::vector<std::array<double, 2>> offsets(12);
    for (auto& q : offsets) q = {1e-4 * u(rng), 3e-4 * u(rng)};
    for (std::size_t i = 0; i < pts.size(); ++i) pts[i] = {0.7 + offsets[i][0], 0.8 + offsets[i][1]};
    const detail::WorstDistance h = [&](const double* b, double* s) {
      double most = 0;
      std::size_t at = 0;
      for (std::size_t i = 0; i < pts.size(); ++i) {
        const double r = std::hypot(b[0] - pts[i][0], b[1] - pts[i][1]);
        if (r > most) most = r, at = i;
      }
      s[0] = most > 0 ? (b[0] - pts[at][0]) / most : 0.0;
      s[1] = most > 0 ? (b[1] - pts[at][1]) / most : 0.0;
      return most;
    };
    // Start at the mean, as bias() would: the worst distance from it is up to twice the radius.
    double b[2] = {0, 0};
    for (const auto& q : pts) b[0] += q[0] / 12, b[1] += q[1] / 12;
    double s[2];
    const double start = h(b, s);
    const auto r = detail::minimise_worst_distance(h, 2, 2 * start, b, 1e-3, 0.0, 1.0, 1000);
    const double exact = enclosing_radius(offsets);
    EXPECT_LE(r.worst, exact * (1 + 1.01e-3)) << "trial " << trial;
    EXPECT_GE(r.worst, exact * (1 - 1e-9));
    EXPECT_LE(r.lower_bound, exact * (1 + 1e-9));
    double check[2];
    EXPECT_DOUBLE_EQ(h(b, check), r.worst);  // b is the point whose value is reported
    EXPECT_LT(r.evaluations, 200);
  }
}

// d = 1: an interval of points, the minimiser is its middle.
TEST(GapMinimisingBias, OneOutputFindsTheMiddle) {
  const detail::WorstDistance h = [](const double* b, double* s) {
    const double lo = std::abs(b[0] - 0.2), hi = std::abs(b[0] - 0.5);
    s[0] = lo >= hi ? sign(b[0] - 0.2) : sign(b[0] - 0.5);
    return std::max(lo, hi);
  };
  double b = 0.45;
  const auto r = detail::minimise_worst_distance(h, 1, 1.0, &b, 1e-6, 0.0, 10.0, 200);
  EXPECT_NEAR(b, 0.35, 1e-6);
  EXPECT_NEAR(r.worst, 0.15, 1e-6);
}

class TangentCone : public ::testing::TestWithParam<LossNorm> {};

// x = P_T(u), T the tangent cone of the q-ball at G, exactly when x is in T and u - x lies in the
// normal cone (tau times the subdifferential of ||.||_q at G, tau >= 0) and is orthogonal to x.
// The function returns x / |x|; the projection is then (u . x) x.
TEST_P(TangentCone, ProjectionMeetsItsOptimalityConditions) {
  const LossNorm p = GetParam();
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int moved = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::Index d = 2 + trial % 3;
    std::vector<double> G(d), dir(d), x(d);
    for (auto& v : G) v = u(rng);
    for (auto& v : dir) v = u(rng);
    if (trial % 4 == 1) G[d - 1] = 0;
    if (trial % 4 == 2) G[1] = std::copysign(std::abs(G[0]), G[1]);
    x = dir;
    if (!detail::project_on_tangent_cone(G.data(), d, p, x.data())) continue;
    EXPECT_LE(dual_norm_directional(G.data(), x.data(), d, p), 1e-12) << "trial " << trial;  // in T
    double ux = 0;
    for (Eigen::Index k = 0; k < d; ++k) ux += dir[k] * x[k];
    ASSERT_GE(ux, -1e-12);
    std::vector<double> r(d);
    double rx = 0;
    for (Eigen::Index k = 0; k < d; ++k) {
      r[k] = dir[k] - ux * x[k];
      rx += r[k] * x[k];
    }
    EXPECT_NEAR(rx, 0.0, 1e-12);
    double rn = 0;
    for (double v : r) rn = std::max(rn, std::abs(v));
    if (rn < 1e-12) continue;  // u was in T
    ++moved;
    double n = 0;
    for (double v : G) n = std::max(n, std::abs(v));
    if (p == LossNorm::infinity) {  // q = 1: r = tau s on the support, |r_k| <= tau off it
      double tau = -1;
      for (Eigen::Index k = 0; k < d; ++k) {
        if (G[k] != 0) {
          if (tau < 0) tau = sign(G[k]) * r[k];
          EXPECT_NEAR(sign(G[k]) * r[k], tau, 1e-12);
        }
      }
      EXPECT_GE(tau, -1e-12);
      for (Eigen::Index k = 0; k < d; ++k) {
        if (G[k] == 0) {
          EXPECT_LE(std::abs(r[k]), tau + 1e-12);
        }
      }
    } else {  // q = inf: r on the maximal coordinates, with the signs of G
      for (Eigen::Index k = 0; k < d; ++k) {
        if (std::abs(G[k]) == n) {
          EXPECT_GE(sign(G[k]) * r[k], -1e-12);
        } else {
          EXPECT_NEAR(r[k], 0.0, 1e-12);
        }
      }
    }
  }
  EXPECT_GT(moved, 50);  // most random directions point partly out of the ball
}

INSTANTIATE_TEST_SUITE_P(PolyhedralNorms, TangentCone, ::testing::Values(LossNorm::one, LossNorm::infinity));

}  // namespace
}  // namespace rigdrive::svr
