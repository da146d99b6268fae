#include "first_order.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

namespace rigdrive::svr::detail {
namespace {

double sign(double x) { return x > 0 ? 1.0 : (x < 0 ? -1.0 : 0.0); }

}  // namespace

void axis_rates(const SmoState& s, Index i, double* up, double* dn) {
  const double* Gi = s.G(i);
  const double* gi = s.g(i);
  const double nrm = s.norm(i);
  const bool bound = s.at_bound(i);
  const Index d = s.d;
  const double eps = s.epsilon;
  // N'(G; +e_k) and N'(G; -e_k) of the dual norm.
  auto finish = [&](Index k, double dplus, double dminus) {
    up[k] = (bound && dplus > 0) ? -kInf : -(gi[k] + eps * dplus);
    dn[k] = (bound && dminus > 0) ? kInf : -gi[k] + eps * dminus;
  };
  switch (s.loss) {
    case LossNorm::two:
      for (Index k = 0; k < d; ++k) {
        const double v = nrm > 0 ? Gi[k] / nrm : 1.0;
        finish(k, nrm > 0 ? v : 1.0, nrm > 0 ? -v : 1.0);
      }
      return;
    case LossNorm::infinity:  // q = 1
      for (Index k = 0; k < d; ++k) {
        const double sg = sign(Gi[k]);
        finish(k, Gi[k] != 0 ? sg : 1.0, Gi[k] != 0 ? -sg : 1.0);
      }
      return;
    case LossNorm::one: {  // q = inf
      if (nrm == 0) {
        for (Index k = 0; k < d; ++k) finish(k, 1.0, 1.0);
        return;
      }
      Index ties = 0;
      for (Index k = 0; k < d; ++k) ties += std::abs(Gi[k]) >= nrm * (1 - 1e-14);
      for (Index k = 0; k < d; ++k) {
        if (std::abs(Gi[k]) >= nrm * (1 - 1e-14)) {
          const double sg = sign(Gi[k]);
          finish(k, ties > 1 ? std::max(sg, 0.0) : sg, ties > 1 ? std::max(-sg, 0.0) : -sg);
        } else {
          finish(k, 0.0, 0.0);
        }
      }
      return;
    }
  }
}

void direction_rates(const SmoState& s, Index i, const double* dir, double& up, double& dn) {
  const Index d = s.d;
  const double* gi = s.g(i);
  std::array<double, 16> small{};
  std::vector<double> large;
  double* neg = small.data();
  if (d > 16) {
    large.resize(static_cast<std::size_t>(d));
    neg = large.data();
  }
  for (Index k = 0; k < d; ++k) neg[k] = -dir[k];
  const double dplus = dual_norm_directional(s.G(i), dir, d, s.loss);
  const double dminus = dual_norm_directional(s.G(i), neg, d, s.loss);
  double gd = 0;
  for (Index k = 0; k < d; ++k) gd += gi[k] * dir[k];
  const bool bound = s.at_bound(i);
  // A steered direction is tangent to the ball up to rounding; tangent moves are feasible to first order.
  up = (bound && dplus > 1e-12) ? -kInf : -(gd + s.epsilon * dplus);
  dn = (bound && dminus > 1e-12) ? kInf : -gd + s.epsilon * dminus;
}

Eigen::VectorXd per_output_bias(const SmoState& s) {
  const Index d = s.d;
  Eigen::VectorXd b(d);
  std::vector<double> up(static_cast<std::size_t>(d)), dn(up.size());
  std::vector<double> sum(up.size(), 0.0), lo(up.size(), -kInf), hi(up.size(), kInf);
  std::vector<Index> count(up.size(), 0);
  for (Index i = 0; i < s.l; ++i) {
    axis_rates(s, i, up.data(), dn.data());
    const bool free_sv = s.norm(i) > 0 && !s.at_bound(i);
    for (Index k = 0; k < d; ++k) {
      const auto uk = static_cast<std::size_t>(k);
      lo[uk] = std::max(lo[uk], up[uk]);
      hi[uk] = std::min(hi[uk], dn[uk]);
      if (free_sv && std::abs(up[uk] - dn[uk]) <= 1e-9 * (1 + std::abs(up[uk]))) {
        sum[uk] += up[uk];
        ++count[uk];
      }
    }
  }
  for (Index k = 0; k < d; ++k) {
    const auto uk = static_cast<std::size_t>(k);
    if (count[uk] > 0) {
      b(k) = sum[uk] / static_cast<double>(count[uk]);
    } else if (std::isfinite(lo[uk]) && std::isfinite(hi[uk])) {
      b(k) = 0.5 * (lo[uk] + hi[uk]);
    } else {
      b(k) = std::isfinite(lo[uk]) ? lo[uk] : (std::isfinite(hi[uk]) ? hi[uk] : 0.0);
    }
  }
  return b;
}

}  // namespace rigdrive::svr::detail
