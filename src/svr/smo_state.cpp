#include "smo_state.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace rigdrive::svr::detail {

SmoState::SmoState(const DualProblem& problem, double cache_mb)
    : l(problem.size()), n(problem.inputs.cols()), d(problem.outputs()), C(problem.C), epsilon(problem.epsilon),
      loss(problem.loss_norm), is_active(static_cast<std::size_t>(l), true),
      inputs_(static_cast<std::size_t>(l * n)), targets_(static_cast<std::size_t>(l * d)),
      gamma_(targets_.size(), 0.0), grad_(targets_.size()), norm_(static_cast<std::size_t>(l), 0.0),
      inv_norm_(norm_.size(), 0.0) {
  for (Index i = 0; i < l; ++i) {
    for (Index k = 0; k < n; ++k) inputs_[static_cast<std::size_t>(i * n + k)] = problem.inputs(i, k);
    for (Index k = 0; k < d; ++k) targets_[static_cast<std::size_t>(i * d + k)] = problem.targets(i, k);
  }
  cache.emplace(inputs_.data(), l, n, problem.kernel, cache_mb);
  active.resize(static_cast<std::size_t>(l));
  for (Index i = 0; i < l; ++i) active[static_cast<std::size_t>(i)] = i;
}

void SmoState::set_norm(Index i) {
  const double nrm = dual_norm(G(i), d, loss);
  norm_[static_cast<std::size_t>(i)] = nrm;
  inv_norm_[static_cast<std::size_t>(i)] = nrm > 0 ? 1.0 / nrm : 0.0;
}

void SmoState::start_from(const Eigen::MatrixXd& G0) {
  for (Index i = 0; i < l; ++i)
    for (Index k = 0; k < d; ++k) g(i)[k] = -y(i)[k];
  if (G0.size() == 0) return;
  if (G0.rows() > l || G0.cols() != d)
    throw std::invalid_argument("svr warm start: initial Gamma is " + std::to_string(G0.rows()) + " x " +
                                std::to_string(G0.cols()) + ", expected at most " + std::to_string(l) +
                                " rows and " + std::to_string(d) + " columns");
  if (!G0.allFinite()) throw std::invalid_argument("svr warm start: initial Gamma has NaN or Inf");
  const Eigen::VectorXd sum = G0.colwise().sum().transpose();
  if (sum.cwiseAbs().maxCoeff() > 1e-9 * C * static_cast<double>(std::max<Index>(G0.rows(), 1)))
    throw std::invalid_argument("svr warm start: initial Gamma does not sum to zero");
  for (Index i = 0; i < G0.rows(); ++i) {
    for (Index k = 0; k < d; ++k) G(i)[k] = G0(i, k);
    double nrm = dual_norm(G(i), d, loss);
    if (nrm > C * (1 + 1e-9))
      throw std::invalid_argument("svr warm start: row " + std::to_string(i + 1) + " has ||Gamma||_q = " +
                                  std::to_string(nrm) + " > C");
    if (nrm > C) {  // rounding only: put it back on the ball
      for (Index k = 0; k < d; ++k) G(i)[k] *= C / nrm;
      nrm = C;
    }
    norm_[static_cast<std::size_t>(i)] = nrm;
    inv_norm_[static_cast<std::size_t>(i)] = nrm > 0 ? 1.0 / nrm : 0.0;
  }
  for (Index j = 0; j < G0.rows(); ++j) {
    if (norm(j) == 0) continue;
    const float* Kj = cache->row(j, active, true);
    for (Index i = 0; i < l; ++i)
      for (Index k = 0; k < d; ++k) g(i)[k] += static_cast<double>(Kj[i]) * G(j)[k];
  }
}

void SmoState::unshrink() {
  if (!all_active()) {
    std::vector<Index> svs;
    for (Index j = 0; j < l; ++j)
      if (norm(j) > 0) svs.push_back(j);
    std::vector<Index> rows;
    for (Index i = 0; i < l; ++i)
      if (!is_active[static_cast<std::size_t>(i)]) rows.push_back(i);
    const auto du = static_cast<std::size_t>(d);
    std::vector<double> weights(svs.size() * du), grad(rows.size() * du);
    for (std::size_t c = 0; c < svs.size(); ++c)
      for (Index k = 0; k < d; ++k) weights[c * du + static_cast<std::size_t>(k)] = G(svs[c])[k];
    for (std::size_t r = 0; r < rows.size(); ++r)
      for (Index k = 0; k < d; ++k) grad[r * du + static_cast<std::size_t>(k)] = -y(rows[r])[k];
    cache->add_products(rows, svs, weights.data(), d, grad.data());
    for (std::size_t r = 0; r < rows.size(); ++r)
      for (Index k = 0; k < d; ++k) g(rows[r])[k] = grad[r * du + static_cast<std::size_t>(k)];
  }
  active.resize(static_cast<std::size_t>(l));
  for (Index i = 0; i < l; ++i) active[static_cast<std::size_t>(i)] = i;
  std::fill(is_active.begin(), is_active.end(), true);
  cache->grow_active_set();
}

double SmoState::objective() const {
  // F = sum_i 1/2 G_i.(g_i + y_i) - y_i.G_i + eps ||G_i||_q = sum_i 1/2 G_i.(g_i - y_i) + eps ||G_i||_q
  double f = 0;
  for (Index i = 0; i < l; ++i) {
    if (norm(i) == 0) continue;
    for (Index k = 0; k < d; ++k) f += 0.5 * G(i)[k] * (g(i)[k] - y(i)[k]);
    f += epsilon * norm(i);
  }
  return f;
}

}  // namespace rigdrive::svr::detail
