#include "pair_plane.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

namespace rigdrive::svr::detail {
namespace {

// The subproblem in the plane: s = (sigma, 0) with sigma >= 0, c = (c1, c2) with c2 >= 0 (e2 is
// chosen along c's part off s), so the best b is >= 0 (b and -b see the same balls; c2 >= 0
// prefers +b).
struct Plane {
  double sigma, c1, c2, eta, eps, C;

  // The lens at a: |b| <= half_width(a), the nearer of its two circles. C^2 - a^2 as a product:
  // near a = C the difference of squares cancelled to 1e-16 absolute, which the square root
  // turned into 1e-12 of width where the lens is 1e-4 wide (the best point 1e-12 inside its ball).
  double half_width(double a) const {
    const double own = (C - a) * (C + a), partner = (C - sigma + a) * (C + sigma - a);
    return std::sqrt(std::max(0.0, std::min(own, partner)));
  }

  // d/db of the objective at (a, b), b >= 0; the subgradient 0 of a norm at its kink.
  double slope_b(double a, double b) const {
    const double r1 = std::sqrt(a * a + b * b), r2 = std::sqrt((sigma - a) * (sigma - a) + b * b);
    return eta * (b - c2) + (r1 > 0 ? eps * b / r1 : 0.0) + (r2 > 0 ? eps * b / r2 : 0.0);
  }

  double curvature_b(double a, double b) const {
    const double r1 = std::sqrt(a * a + b * b), r2 = std::sqrt((sigma - a) * (sigma - a) + b * b);
    const double a2 = (sigma - a) * (sigma - a);
    return eta + (r1 > 0 ? eps * a * a / (r1 * r1 * r1) : 0.0) + (r2 > 0 ? eps * a2 / (r2 * r2 * r2) : 0.0);
  }

  // The best b in [0, width] for this a: the root of the increasing slope_b, by Newton's method
  // kept inside a bracket. slope_b is concave in b, so once left of the root Newton's iterates
  // climb to it monotonically; the bracket catches the first step from the right and the kink
  // at b = 0 (a = 0: the root may be 0 itself, approached by halving).
  double best_b(double a, double width) const {
    double hi = std::min(c2, width);
    if (hi <= 0) return 0.0;
    if (slope_b(a, hi) <= 0) return hi;  // only when the lens stops b short of c2
    double lo = 0, x = hi;
    for (int it = 0; it < 200; ++it) {
      const double f = slope_b(a, x);
      if (f == 0) return x;
      (f < 0 ? lo : hi) = x;
      double next = x - f / curvature_b(a, x);
      if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
      if (std::abs(next - x) <= 1e-16 * std::max(std::abs(x), c2) || hi - lo <= 1e-300) return next;
      x = next;
    }
    return x;
  }

  // phi'(a), phi(a) = min over b of the objective: the partial derivative in a at the best b
  // (envelope theorem), plus, where the lens' edge holds b back, the slope in b times the edge's
  // own slope, since b then moves with the edge. phi is convex (a partial minimum of a convex
  // function over a convex set), so the sign of phi' brackets its minimum.
  double slope_a(double a, double* b_out) const {
    const double width = half_width(a);
    const double b = best_b(a, width);
    *b_out = b;
    const double r1 = std::sqrt(a * a + b * b), r2 = std::sqrt((sigma - a) * (sigma - a) + b * b);
    double g = eta * (a - c1) + (r1 > 0 ? eps * a / r1 : 0.0) + (r2 > 0 ? eps * (a - sigma) / r2 : 0.0);
    if (b == width && width > 0) {
      const double edge_slope = a > 0.5 * sigma ? -a / width : (sigma - a) / width;
      g += slope_b(a, b) * edge_slope;
    }
    return g;
  }
};

}  // namespace

bool solve_pair_in_plane(const PairProblem& p, double* u) {
  const Eigen::Index d = p.d;
  double sn2 = 0, cn2 = 0;
  for (Eigen::Index k = 0; k < d; ++k) {
    sn2 += p.s[k] * p.s[k];
    cn2 += p.c[k] * p.c[k];
  }
  const double sn = std::sqrt(sn2);
  if (sn > 2 * p.C * (1 + 1e-12)) return false;
  std::vector<double> e1(static_cast<std::size_t>(d), 0.0), e2(e1.size(), 0.0);
  if (sn > 0) {
    for (Eigen::Index k = 0; k < d; ++k) e1[k] = p.s[k] / sn;
  } else if (cn2 > 0) {
    const double cn = std::sqrt(cn2);
    for (Eigen::Index k = 0; k < d; ++k) e1[k] = p.c[k] / cn;
  } else {  // s = c = 0: eta/2 |u|^2 + 2 eps |u| is least at 0
    std::fill(u, u + d, 0.0);
    return true;
  }
  double c1 = 0;
  for (Eigen::Index k = 0; k < d; ++k) c1 += p.c[k] * e1[k];
  double c2 = 0;
  for (Eigen::Index k = 0; k < d; ++k) {
    e2[k] = p.c[k] - c1 * e1[k];
    c2 += e2[k] * e2[k];
  }
  c2 = std::sqrt(c2);
  if (c2 > 0)
    for (Eigen::Index k = 0; k < d; ++k) e2[k] /= c2;
  const Plane plane{std::min(sn, 2 * p.C), c1, c2, p.eta, p.epsilon, p.C};

  // a ranges over [sigma - C, C], where both circles leave room; bisection on the sign of phi'.
  double lo = plane.sigma - p.C, hi = p.C, b = 0;
  const double resolution = 1e-16 * (p.C + std::abs(c1));
  for (int it = 0; it < 200 && hi - lo > resolution; ++it) {
    const double mid = 0.5 * (lo + hi);
    const double g = plane.slope_a(mid, &b);
    if (g == 0) {
      lo = hi = mid;
      break;
    }
    (g < 0 ? lo : hi) = mid;
  }
  const double a = 0.5 * (lo + hi);
  b = plane.best_b(a, plane.half_width(a));
  for (Eigen::Index k = 0; k < d; ++k) u[k] = a * e1[k] + b * e2[k];
  return true;
}

}  // namespace rigdrive::svr::detail
