#include "tangent_cone.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <vector>

namespace rigdrive::svr::detail {
namespace {

double sign(double x) { return x > 0 ? 1.0 : (x < 0 ? -1.0 : 0.0); }

// q = 1: the cone is { u : sum_{G_k != 0} s_k u_k + sum_{G_k = 0} |u_k| <= 0 }, s = sign(G). Its
// projection is u - lambda z with z in the subdifferential of ||.||_1 at u's image, lambda >= 0
// the root of phi(lambda) = sum_P s_k u_k - lambda |P| + sum_Z (|u_k| - lambda)_+, which falls
// strictly (slope <= -|P| < 0) and is piecewise linear with breaks at the |u_k|, k in Z.
void project_l1(const double* G, Eigen::Index d, double* u) {
  double on_support = 0, off_support = 0;
  double support = 0;
  thread_local std::vector<double> breaks;
  breaks.clear();
  for (Eigen::Index k = 0; k < d; ++k) {
    if (G[k] != 0) {
      on_support += sign(G[k]) * u[k];
      support += 1;
    } else {
      off_support += std::abs(u[k]);
      breaks.push_back(std::abs(u[k]));
    }
  }
  if (on_support + off_support <= 0) return;
  std::sort(breaks.begin(), breaks.end(), std::greater<>());
  // With the m largest |u_k| of Z above lambda: phi = on_support + sum_m - lambda (|P| + m).
  double lambda = 0, sum = 0;
  for (std::size_t m = 0; m <= breaks.size(); ++m) {
    lambda = (on_support + sum) / (support + static_cast<double>(m));
    const double below = m < breaks.size() ? breaks[m] : 0.0;
    if (lambda >= below) break;  // the m-th interval holds the root
    sum += breaks[m];
  }
  for (Eigen::Index k = 0; k < d; ++k) {
    if (G[k] != 0) {
      u[k] -= lambda * sign(G[k]);
    } else {
      u[k] = sign(u[k]) * std::max(std::abs(u[k]) - lambda, 0.0);
    }
  }
}

// q = inf: the cone is { u : s_k u_k <= 0 on the coordinates where |G_k| is the norm } (the same
// 1e-14 tie rule as the solver's rates), a product of half-lines: clip.
void project_linf(const double* G, Eigen::Index d, double* u) {
  double n = 0;
  for (Eigen::Index k = 0; k < d; ++k) n = std::max(n, std::abs(G[k]));
  for (Eigen::Index k = 0; k < d; ++k)
    if (std::abs(G[k]) >= n * (1 - 1e-14) && sign(G[k]) * u[k] > 0) u[k] = 0;
}

}  // namespace

bool project_on_tangent_cone(const double* G, Eigen::Index d, LossNorm p, double* dir) {
  if (p == LossNorm::infinity) project_l1(G, d, dir);
  if (p == LossNorm::one) project_linf(G, d, dir);
  double len2 = 0;
  for (Eigen::Index k = 0; k < d; ++k) len2 += dir[k] * dir[k];
  if (len2 < 1e-12) return false;
  const double len = std::sqrt(len2);
  for (Eigen::Index k = 0; k < d; ++k) dir[k] /= len;
  return true;
}

}  // namespace rigdrive::svr::detail
