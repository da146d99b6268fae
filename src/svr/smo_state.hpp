#pragma once
// The SMO solver's state (smo.hpp), as LIBSVM's Solver keeps it: the dual iterate G, the gradient
// g = K G - y kept up to date for every active row, each row's dual norm, the active set (the rows
// not shrunk) and the kernel-row cache. Row-major: row i of G and g starts at i * d. The pieces of
// the solver (selection, step, shrinking, Newton's finish) read and write it directly. Private to
// the solver.

#include "kernel_cache.hpp"

#include "rigdrive/svr/dual.hpp"

#include <Eigen/Core>

#include <algorithm>
#include <limits>
#include <optional>
#include <vector>

namespace rigdrive::svr::detail {

using Index = Eigen::Index;

inline constexpr double kInf = std::numeric_limits<double>::infinity();
inline constexpr double kTau = 1e-12;  // LIBSVM's TAU: curvature floor for non-positive-definite pairs

class SmoState {
 public:
  SmoState(const DualProblem& problem, double cache_mb);

  // g = -y, then G from `initial` (at most l rows, the rest zero) with its gradient; empty: G = 0.
  // Throws std::invalid_argument when `initial` is not feasible.
  void start_from(const Eigen::MatrixXd& initial);
  // Every row active again, the gradients of the rows that were set aside rebuilt.
  void unshrink();

  const double* G(Index i) const { return &gamma_[at(i, d)]; }
  const double* g(Index i) const { return &grad_[at(i, d)]; }
  double* G(Index i) { return &gamma_[at(i, d)]; }
  double* g(Index i) { return &grad_[at(i, d)]; }
  const double* y(Index i) const { return &targets_[at(i, d)]; }
  double norm(Index i) const { return norm_[static_cast<std::size_t>(i)]; }
  double inverse_norm(Index i) const { return inv_norm_[static_cast<std::size_t>(i)]; }
  // ||G_i||_q and 1 / ||G_i||_q (0 at G_i = 0) after G_i changed.
  void set_norm(Index i);

  // On the ball ||G_i||_q = C. For d > 1 the iterative pair solver leaves rows 1e-13 inside it;
  // taken as free, such a row's optimality set is a point that a crawl of 1e-14 steps chases for
  // ever. 1e-9 is the margin optimality_residual (dual.hpp) uses to call a row bounded.
  bool at_bound(Index i) const { return norm(i) >= C * (1 - (d == 1 ? 1e-12 : 1e-9)); }
  bool all_active() const { return static_cast<Index>(active.size()) == l; }
  // Row i of K, valid on the active rows.
  const float* kernel_row(Index i) { return cache->row(i, active, all_active()); }
  // eta of the pair (i, j) from K_ii and row i: K_ii + K_jj - 2 K_ij, floored at LIBSVM's TAU.
  double curvature(double Kii, const float* Ki, Index j) const {
    const double a = Kii + cache->diagonal(j) - 2.0 * static_cast<double>(Ki[j]);
    return a <= 0 ? kTau : a;
  }

  // F(G) from the gradient (LIBSVM's obj for d = 1).
  double objective() const;
  Index support_vectors() const {
    return static_cast<Index>(std::count_if(norm_.begin(), norm_.end(), [](double v) { return v > 0; }));
  }

  const Index l, n, d;
  const double C, epsilon;
  const LossNorm loss;
  std::vector<Index> active;     // the rows not shrunk
  std::vector<bool> is_active;
  std::optional<KernelRowCache> cache;

  // The whole of G, g and the norms, for Newton's finish (which replaces them, or puts them back).
  std::vector<double>& gamma() { return gamma_; }
  std::vector<double>& gradient() { return grad_; }
  std::vector<double>& norms() { return norm_; }
  std::vector<double>& inverse_norms() { return inv_norm_; }

 private:
  static std::size_t at(Index i, Index stride) { return static_cast<std::size_t>(i * stride); }
  std::vector<double> inputs_, targets_, gamma_, grad_, norm_, inv_norm_;
};

}  // namespace rigdrive::svr::detail
