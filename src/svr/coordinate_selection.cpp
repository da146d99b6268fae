#include "coordinate_selection.hpp"

#include "first_order.hpp"

#include <algorithm>

namespace rigdrive::svr::detail {

CoordinateSelection::CoordinateSelection(SmoState& state) : WorkingSetSelection(state) {
  const auto size = static_cast<std::size_t>(state.l * state.d);
  rates_.up.resize(size);
  rates_.dn.resize(size);
}

double CoordinateSelection::select(WorkingPair& pair) {
  const SmoState& s = state_;
  const Index d = s.d;
  auto& maxup = rates_.maxup;
  auto& mindn = rates_.mindn;
  maxup.assign(static_cast<std::size_t>(d), -kInf);
  mindn.assign(static_cast<std::size_t>(d), kInf);
  argmaxup_.assign(static_cast<std::size_t>(d), -1);
  for (const Index i : s.active) {
    double* up = &rates_.up[static_cast<std::size_t>(i * d)];
    double* dn = &rates_.dn[static_cast<std::size_t>(i * d)];
    axis_rates(s, i, up, dn);
    for (Index k = 0; k < d; ++k) {
      const auto uk = static_cast<std::size_t>(k);
      if (up[k] > maxup[uk]) {
        maxup[uk] = up[k];
        argmaxup_[uk] = i;
      }
      mindn[uk] = std::min(mindn[uk], dn[k]);
    }
  }
  // The axis with the largest first-order violation picks i (as LIBSVM's Gmax).
  double gap = -kInf;
  std::size_t best_k = 0;
  for (std::size_t k = 0; k < maxup.size(); ++k) {
    const double v = maxup[k] - mindn[k];
    if (v > gap) {
      gap = v;
      best_k = k;
    }
  }
  const Index best_i = argmaxup_[best_k];
  const double best_up = maxup[best_k];
  pair.i = pair.j = -1;
  if (best_i < 0 || !(gap > 0)) return std::max(gap, 0.0);
  // Second order: among j with dn_j < up_i, maximize (up_i - dn_j)^2 / (K_ii + K_jj - 2 K_ij).
  const float* Ki = state_.kernel_row(best_i);
  const double Kii = s.cache->diagonal(best_i);
  double best_gain = -kInf;
  for (const Index j : s.active) {
    const double dnj = rates_.dn[static_cast<std::size_t>(j * d) + best_k];
    const double b = best_up - dnj;
    if (!(b > 0) || j == best_i) continue;
    const double a = s.curvature(Kii, Ki, j);
    const double gain = b * b / a;
    if (gain > best_gain) {
      best_gain = gain;
      pair.j = j;
    }
  }
  if (pair.j >= 0) pair.i = best_i;
  return gap;
}

}  // namespace rigdrive::svr::detail
