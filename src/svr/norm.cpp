#include "rigdrive/svr/norm.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace rigdrive::svr {
namespace {

double norm1(const double* v, Eigen::Index d) {
  double s = 0;
  for (Eigen::Index k = 0; k < d; ++k) s += std::abs(v[k]);
  return s;
}
double norm2(const double* v, Eigen::Index d) {
  double s = 0;
  for (Eigen::Index k = 0; k < d; ++k) s += v[k] * v[k];
  return std::sqrt(s);
}
double norminf(const double* v, Eigen::Index d) {
  double s = 0;
  for (Eigen::Index k = 0; k < d; ++k) s = std::max(s, std::abs(v[k]));
  return s;
}
double sign(double x) { return x > 0 ? 1.0 : (x < 0 ? -1.0 : 0.0); }

// tau >= 0 with sum_k (a_k - tau)_+ = r, for a_k >= 0 whose sum exceeds r > 0: the threshold
// of the projection onto the l1 ball (sort and scan; d is small).
double l1_threshold(const double* a, Eigen::Index d, double r) {
  thread_local std::vector<double> s;  // the pair solver calls this thousands of times per step
  s.assign(a, a + d);
  std::sort(s.begin(), s.end(), std::greater<>());
  double cumulative = 0, tau = 0;
  for (std::size_t k = 0; k < s.size(); ++k) {
    cumulative += s[k];
    const double t = (cumulative - r) / static_cast<double>(k + 1);
    if (k + 1 == s.size() || s[k + 1] <= t) {
      tau = t;
      break;
    }
  }
  return std::max(tau, 0.0);
}

}  // namespace

double dual_norm(const double* v, Eigen::Index d, LossNorm p) {
  switch (p) {
    case LossNorm::two: return norm2(v, d);
    case LossNorm::one: return norminf(v, d);
    case LossNorm::infinity: return norm1(v, d);
  }
  return 0;
}

double loss_norm(const double* v, Eigen::Index d, LossNorm p) {
  switch (p) {
    case LossNorm::two: return norm2(v, d);
    case LossNorm::one: return norm1(v, d);
    case LossNorm::infinity: return norminf(v, d);
  }
  return 0;
}

double dual_norm_directional(const double* g, const double* dir, Eigen::Index d, LossNorm p) {
  switch (p) {
    case LossNorm::two: {
      const double n = norm2(g, d);
      if (n == 0) return norm2(dir, d);
      double s = 0;
      for (Eigen::Index k = 0; k < d; ++k) s += g[k] * dir[k];
      return s / n;
    }
    case LossNorm::infinity: {  // q = 1
      double s = 0;
      for (Eigen::Index k = 0; k < d; ++k) s += g[k] != 0 ? sign(g[k]) * dir[k] : std::abs(dir[k]);
      return s;
    }
    case LossNorm::one: {  // q = infinity: max over the coordinates that attain the norm
      const double n = norminf(g, d);
      if (n == 0) return norminf(dir, d);
      double best = -std::numeric_limits<double>::infinity();
      for (Eigen::Index k = 0; k < d; ++k)
        if (std::abs(g[k]) >= n * (1 - 1e-14)) best = std::max(best, sign(g[k]) * dir[k]);
      return best;
    }
  }
  return 0;
}

void prox_dual_norm_ball(const double* c, Eigen::Index d, double lambda, double radius, LossNorm p,
                         double* u) {
  switch (p) {
    case LossNorm::two: {
      const double n = norm2(c, d);
      const double target = std::min(n - lambda, radius);
      const double f = (n <= lambda || n == 0) ? 0.0 : target / n;
      for (Eigen::Index k = 0; k < d; ++k) u[k] = f * c[k];
      return;
    }
    case LossNorm::infinity: {  // q = 1: soft threshold, raised until the l1 ball holds
      thread_local std::vector<double> a;
      a.resize(static_cast<std::size_t>(d));
      double after = 0;
      for (Eigen::Index k = 0; k < d; ++k) {
        a[static_cast<std::size_t>(k)] = std::abs(c[k]);
        after += std::max(std::abs(c[k]) - lambda, 0.0);
      }
      double theta = lambda;
      if (after > radius) theta = std::max(lambda, l1_threshold(a.data(), d, radius));
      for (Eigen::Index k = 0; k < d; ++k) u[k] = sign(c[k]) * std::max(std::abs(c[k]) - theta, 0.0);
      return;
    }
    case LossNorm::one: {  // q = inf: u = c - P_{l1 ball lambda}(c) (Moreau), then clip to radius
      thread_local std::vector<double> a;
      a.resize(static_cast<std::size_t>(d));
      for (Eigen::Index k = 0; k < d; ++k) a[static_cast<std::size_t>(k)] = std::abs(c[k]);
      if (norm1(c, d) <= lambda) {
        for (Eigen::Index k = 0; k < d; ++k) u[k] = 0;
        return;
      }
      const double level = std::min(l1_threshold(a.data(), d, lambda), radius);
      for (Eigen::Index k = 0; k < d; ++k) u[k] = sign(c[k]) * std::min(std::abs(c[k]), level);
      return;
    }
  }
}

LossNorm parse_loss_norm(std::string_view text) {
  if (text == "2") return LossNorm::two;
  if (text == "1") return LossNorm::one;
  if (text == "inf" || text == "infinity") return LossNorm::infinity;
  throw std::invalid_argument("unsupported loss norm p = '" + std::string(text) +
                              "' (supported: 1, 2, inf)");
}

std::string_view to_string(LossNorm p) {
  switch (p) {
    case LossNorm::one: return "1";
    case LossNorm::two: return "2";
    case LossNorm::infinity: return "inf";
  }
  return "?";
}

LossNorm loss_norm_from_number(double p) {
  if (p == 1.0) return LossNorm::one;
  if (p == 2.0) return LossNorm::two;
  if (std::isinf(p) && p > 0) return LossNorm::infinity;
  throw std::invalid_argument("unsupported loss norm p = " + std::to_string(p) +
                              " (supported: 1, 2, infinity; other p have no cheap dual norm here)");
}

}  // namespace rigdrive::svr
