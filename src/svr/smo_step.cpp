#include "smo_step.hpp"

#include "pair_step.hpp"

#include <array>
#include <cmath>
#include <vector>

namespace rigdrive::svr::detail {
namespace {

// The iterative pair solver (d > 1) reaches G = 0 only up to rounding, and s - u leaves residues
// like 1e-19 where G_j should vanish. Such a row would count as a free support vector whose
// direction G / ||G|| is noise: its optimality set becomes a spurious point, the final phase
// steers by it and stalls (the pair step rightly refuses to move). Rows that small are zero.
void snap_to_zero(const SmoState& st, const double* s, double* u) {
  const Index d = st.d;
  const double tiny = 1e-12 * st.C;
  std::array<double, 16> small{};
  std::vector<double> large;
  double* rest = small.data();
  if (d > 16) {
    large.resize(static_cast<std::size_t>(d));
    rest = large.data();
  }
  for (Index k = 0; k < d; ++k) rest[k] = s[k] - u[k];
  if (dual_norm(u, d, st.loss) <= tiny) {
    for (Index k = 0; k < d; ++k) u[k] = 0.0;
  } else if (dual_norm(rest, d, st.loss) <= tiny) {
    for (Index k = 0; k < d; ++k) u[k] = s[k];
  }
}

}  // namespace

bool take_step(SmoState& st, const WorkingPair& pair, bool judge_by_violation, WorkingSetSelection& selection) {
  const Index i = pair.i, j = pair.j, d = st.d;
  const float* Ki = st.kernel_row(i);
  const float* Kj = st.kernel_row(j);
  const double eta = st.curvature(st.cache->diagonal(i), Ki, j);
  std::vector<double> c(static_cast<std::size_t>(d)), s(c.size()), u(c.size()), delta(c.size());
  for (Index k = 0; k < d; ++k) {
    c[k] = st.G(i)[k] - (st.g(i)[k] - st.g(j)[k]) / eta;
    s[k] = st.G(i)[k] + st.G(j)[k];
  }
  PairProblem sub{c.data(), s.data(), st.G(i), d, eta, st.epsilon, st.C, st.loss};
  const double decrease = solve_pair(sub, u.data());
  if (d > 1) snap_to_zero(st, s.data(), u.data());
  bool moved = false;
  for (Index k = 0; k < d; ++k) {
    delta[k] = u[k] - st.G(i)[k];
    moved = moved || delta[k] != 0;
    st.G(i)[k] = u[k];
    st.G(j)[k] = s[k] - u[k];
  }
  st.set_norm(i);
  st.set_norm(j);
  // A decrease at rounding level is no progress: the selection would pick the same pair forever.
  bool progress = moved && decrease > 1e-16 * (1.0 + std::abs(st.epsilon) + st.C);
  // The pair was chosen for a first-order violation v, worth ~v^2 / eta unblocked.
  const double v = pair.violation;
  if (judge_by_violation && decrease <= 1e-9 * std::min(v * v / eta, v * st.C)) progress = false;
  if (moved) selection.update_gradient(Ki, Kj, delta.data());
  return progress;
}

void update_gradient(SmoState& st, const float* Ki, const float* Kj, const double* delta) {
  for (const Index t : st.active) {
    const double w = static_cast<double>(Ki[t]) - static_cast<double>(Kj[t]);
    double* gt = st.g(t);
    for (Index k = 0; k < st.d; ++k) gt[k] += w * delta[k];
  }
}

}  // namespace rigdrive::svr::detail
