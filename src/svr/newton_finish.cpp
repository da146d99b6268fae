#include "newton_finish.hpp"

#include "sphere_newton.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

namespace rigdrive::svr::detail {
namespace {

// The largest dense Newton system, d - 1 unknowns per bound row and d per free row (1000: 8 MB and
// ~0.3 s per factorization).
constexpr Index kMaxUnknowns = 1000;
// Tries per training: a finish whose zero rows still violate leaves the pair steps to go on, and a
// structure not yet the optimum's fails (so does a low-rank kernel's with many free rows, whose
// optimum is not unique). A constant wait between tries beat a growing one.
constexpr std::int64_t kMaxAttempts = 8;
// Rows this near zero (relative to C) are zero: a free row's condition r_i = eps G_i / ||G_i|| is
// linear only within ||dG_i|| << ||G_i||, and a zero row's residue would turn its direction.
constexpr double kZero = 1e-6;

}  // namespace

bool NewtonFinish::due(std::int64_t crawl, std::int64_t iteration) {
  if (crawl <= wait_ || iteration - tried_at_ <= wait_) return false;
  tried_at_ = iteration;
  return true;
}

bool NewtonFinish::finish(SmoState& s, Eigen::VectorXd& b, double tolerance) {
  const Index l = s.l, d = s.d;
  if (!s.all_active() || attempts_ >= kMaxAttempts) return false;
  std::vector<Index> rows, free_rows, all(static_cast<std::size_t>(l));
  for (Index i = 0; i < l; ++i) {
    all[static_cast<std::size_t>(i)] = i;
    if (s.at_bound(i)) {
      rows.push_back(i);
    } else if (s.norm(i) > kZero * s.C) {
      free_rows.push_back(i);
    }
  }
  const auto bound = static_cast<Index>(rows.size());
  rows.insert(rows.end(), free_rows.begin(), free_rows.end());
  const auto m = static_cast<Index>(rows.size());
  if (m < 2 || bound * (d - 1) + (m - bound) * d > kMaxUnknowns) return false;
  ++attempts_;
  const Eigen::MatrixXd K = s.cache->block(rows, rows);
  Eigen::MatrixXd Y(m, d), Gm(m, d);
  for (Index r = 0; r < m; ++r) {
    const Index i = rows[static_cast<std::size_t>(r)];
    for (Index k = 0; k < d; ++k) {
      Y(r, k) = s.y(i)[k];
      Gm(r, k) = s.G(i)[k];
    }
  }
  Eigen::VectorXd nb = b;
  const SphereNewtonResult res = solve_on_spheres(K, Y, s.C, s.epsilon, bound, Gm, nb, 1e-3 * tolerance);
  if (!res.converged) return false;
  // sum_i G_i = 0 exactly, not to Newton's 1e-15: what is left goes to the row it shortens most.
  const Eigen::RowVectorXd sum = Gm.colwise().sum();
  Index absorber = 0;
  for (Index r = 1; r < m; ++r)
    if (Gm.row(r).dot(sum) / Gm.row(r).norm() > Gm.row(absorber).dot(sum) / Gm.row(absorber).norm()) absorber = r;
  Gm.row(absorber) -= sum;
  if (Gm.row(absorber).norm() > s.C * (1 + 1e-12)) return false;
  std::vector<double>& G = s.gamma();
  std::vector<double>& g = s.gradient();
  const std::vector<double> G_before = G, g_before = g, norm_before = s.norms(), inv_before = s.inverse_norms();
  const double f_before = s.objective();
  std::fill(G.begin(), G.end(), 0.0);
  std::vector<double> weights(static_cast<std::size_t>(m * d));
  for (Index r = 0; r < m; ++r)
    for (Index k = 0; k < d; ++k) {
      s.G(rows[static_cast<std::size_t>(r)])[k] = Gm(r, k);
      weights[static_cast<std::size_t>(r * d + k)] = Gm(r, k);
    }
  for (Index i = 0; i < l; ++i)
    for (Index k = 0; k < d; ++k) s.g(i)[k] = -s.y(i)[k];
  s.cache->add_products(all, rows, weights.data(), d, g.data());
  for (Index i = 0; i < l; ++i) s.set_norm(i);
  if (s.objective() > f_before + 1e-12 * (1.0 + std::abs(f_before))) {
    G = G_before;
    g = g_before;
    s.norms() = norm_before;
    s.inverse_norms() = inv_before;
    return false;
  }
  b = nb;
  ++finishes_;
  return true;
}

}  // namespace rigdrive::svr::detail
