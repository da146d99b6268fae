#pragma once
// Classical fourth-order Runge-Kutta over a state vector, with buffers owned by the caller so a
// step allocates nothing. Linear in the state for a linear derivative, so superposition of a
// linear model holds to rounding.

#include <cstddef>
#include <vector>

namespace rigdrive::sim::detail {

struct Rk4Buffers {
  std::vector<double> k1, k2, k3, k4, tmp;
  void resize(std::size_t n) {
    k1.assign(n, 0);
    k2.assign(n, 0);
    k3.assign(n, 0);
    k4.assign(n, 0);
    tmp.assign(n, 0);
  }
};

// deriv(const double* state, double* derivative, bool first_stage)
template <class Derivative>
void rk4_step(std::vector<double>& s, double h, Rk4Buffers& b, Derivative&& deriv) {
  const std::size_t n = s.size();
  deriv(s.data(), b.k1.data(), true);
  for (std::size_t i = 0; i < n; ++i) b.tmp[i] = s[i] + 0.5 * h * b.k1[i];
  deriv(b.tmp.data(), b.k2.data(), false);
  for (std::size_t i = 0; i < n; ++i) b.tmp[i] = s[i] + 0.5 * h * b.k2[i];
  deriv(b.tmp.data(), b.k3.data(), false);
  for (std::size_t i = 0; i < n; ++i) b.tmp[i] = s[i] + h * b.k3[i];
  deriv(b.tmp.data(), b.k4.data(), false);
  for (std::size_t i = 0; i < n; ++i) s[i] += h / 6 * (b.k1[i] + 2 * b.k2[i] + 2 * b.k3[i] + b.k4[i]);
}

}  // namespace rigdrive::sim::detail
