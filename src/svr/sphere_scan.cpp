#include "sphere_scan.hpp"

#include <algorithm>
#include <array>
#include <cmath>

namespace rigdrive::svr::detail {
namespace {

// The squared distance of b from row i's optimality set S_i (bias_set.hpp), given its gradient
// g, Gamma G, ||G|| and 1 / ||G||: a ball of radius eps around -g (G = 0), the point
// w = -g - eps G / ||G|| (free), the ray w - s G / ||G||, s >= 0 (on the ball). A free row's point
// is added to `next` (the sum for the next b). D > 0 fixes the number of outputs at compile time
// (the per-output loops unroll), D = 0 reads it from `dim`.
template <int D>
inline double set_distance2(const double* b, const double* g, const double* G, double nrm, double inv, bool bound,
                            double eps, Index dim, double* next, double& next_count) {
  const Index d = D > 0 ? D : dim;
  if (nrm == 0) {
    double v2 = 0;
    for (Index k = 0; k < d; ++k) v2 += (b[k] + g[k]) * (b[k] + g[k]);
    if (v2 <= eps * eps) return 0.0;
    const double v = std::sqrt(v2);
    return (v - eps) * (v - eps);
  }
  const double f = eps * inv;
  double along = 0;  // (b - w) . G
  for (Index k = 0; k < d; ++k) along += (b[k] + g[k] + f * G[k]) * G[k];
  // On the ball b's foot on the ray is at s = -along / ||G||. Free and bounded rows lie mixed
  // (most rows bounded): selects, not branches.
  const double f2 = f + (bound ? std::max(0.0, -along) * inv * inv : 0.0);
  const double free_row = bound ? 0.0 : 1.0;
  double dist2 = 0;
  for (Index k = 0; k < d; ++k) {
    const double r = b[k] + g[k] + f2 * G[k];
    dist2 += r * r;
    next[k] -= free_row * (g[k] + f * G[k]);
  }
  next_count += free_row;
  return dist2;
}

// Row i's distance into the pass's worst, its point into the next mean.
inline void measure_row(SphereScan& scan, const SmoState& s, Index i) {
  const auto ui = static_cast<std::size_t>(i);
  const double dist2 = set_distance2<0>(scan.b.data(), s.g(i), s.G(i), s.norm(i), s.inverse_norm(i), s.at_bound(i),
                                        s.epsilon, s.d, scan.next.data(), scan.next_count);
  scan.dist[ui] = std::sqrt(dist2);
  if (dist2 > scan.worst2) {
    scan.worst2 = dist2;
    scan.row = i;
  }
}

// update_and_measure for D outputs known at compile time: the per-output loops unroll and the
// pass's accumulators stay in registers (as members they were reloaded after every store to the
// gradient, which might alias them). The same arithmetic as measure_row.
template <int D>
void update_and_measure_fixed(SphereScan& scan, SmoState& s, const float* Ki, const float* Kj, const double* delta) {
  std::array<double, D> bk{}, dk{}, next{};
  for (int k = 0; k < D; ++k) {
    bk[k] = scan.b[static_cast<std::size_t>(k)];
    dk[k] = delta[k];
  }
  const double eps = s.epsilon;
  const double on_ball = s.C * (1 - 1e-9);  // at_bound for d > 1
  double* g = s.gradient().data();
  const double* Gm = s.gamma().data();
  const double* nrm = s.norms().data();
  const double* inv_nrm = s.inverse_norms().data();
  double* dist = scan.dist.data();
  double next_count = 0, worst2 = 0;
  Index row = -1;
  for (const Index t : s.active) {
    const auto ut = static_cast<std::size_t>(t);
    const double w = static_cast<double>(Ki[t]) - static_cast<double>(Kj[t]);
    double* gt = g + ut * D;
    const double* Gt = Gm + ut * D;
    std::array<double, D> gv;
    for (int k = 0; k < D; ++k) {
      gv[k] = gt[k] + w * dk[k];
      gt[k] = gv[k];
    }
    const double n = nrm[ut];
    const double dist2 =
        set_distance2<D>(bk.data(), gv.data(), Gt, n, inv_nrm[ut], n >= on_ball, eps, D, next.data(), next_count);
    dist[ut] = std::sqrt(dist2);
    if (dist2 > worst2) {
      worst2 = dist2;
      row = t;
    }
  }
  for (int k = 0; k < D; ++k) scan.next[static_cast<std::size_t>(k)] = next[k];
  scan.next_count = next_count;
  scan.worst2 = worst2;
  scan.row = row;
}

}  // namespace

void SphereScan::measure(const SmoState& s) {
  worst2 = 0;
  row = -1;
  next.assign(static_cast<std::size_t>(s.d), 0.0);
  next_count = 0;
  dist.resize(static_cast<std::size_t>(s.l));
  for (const Index i : s.active) measure_row(*this, s, i);
  valid = true;
}

void SphereScan::update_and_measure(SmoState& s, const float* Ki, const float* Kj, const double* delta) {
  const Index d = s.d;
  b_is_free_mean = next_count > 0;
  if (next_count > 0) {
    for (Index k = 0; k < d; ++k) b[k] = next[k] / next_count;
  }  // else: no free row, keep the last b (the selection may have placed it)
  next.assign(static_cast<std::size_t>(d), 0.0);
  next_count = 0;
  worst2 = 0;
  row = -1;
  switch (d) {
    case 2: return update_and_measure_fixed<2>(*this, s, Ki, Kj, delta);
    case 3: return update_and_measure_fixed<3>(*this, s, Ki, Kj, delta);
    case 4: return update_and_measure_fixed<4>(*this, s, Ki, Kj, delta);
    default: break;
  }
  for (const Index t : s.active) {
    const double w = static_cast<double>(Ki[t]) - static_cast<double>(Kj[t]);
    double* gt = s.g(t);
    for (Index k = 0; k < d; ++k) gt[k] += w * delta[k];
    measure_row(*this, s, t);
  }
}

}  // namespace rigdrive::svr::detail
