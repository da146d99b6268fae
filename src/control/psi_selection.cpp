#include "rigdrive/control/psi_selection.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <vector>

namespace rigdrive::control {

std::string PsiSelection::describe() const {
  char head[160];
  std::snprintf(head, sizeof head, "C %g, epsilon %g chosen by held-out error from %zu candidates (%.1f s; psi = 0: %.4f):", C,
                epsilon, candidates.size(), seconds, zero_rms);
  std::string out = head;
  for (const PsiCandidate& c : candidates) {
    char item[96];
    std::snprintf(item, sizeof item, " (%g, %g) %.4f/%lld sv", c.C, c.epsilon, c.holdout_rms, static_cast<long long>(c.support_vectors));
    out += item;
  }
  return out;
}

PsiSelection select_psi_parameters(const Eigen::Ref<const Eigen::MatrixXd>& inputs, const Eigen::Ref<const Eigen::MatrixXd>& targets,
                                   const svr::TrainOptions& base, const PsiSelectionOptions& options) {
  if (options.C_grid.empty() || options.epsilon_grid.empty())
    throw std::invalid_argument("psi selection: the C and epsilon grids must not be empty");
  for (double c : options.C_grid)
    if (!(c > 0)) throw std::invalid_argument("psi selection: every C of the grid must be > 0, got " + std::to_string(c));
  for (double e : options.epsilon_grid)
    if (!(e > 0)) throw std::invalid_argument("psi selection: every epsilon of the grid must be > 0, got " + std::to_string(e));
  if (!(options.holdout_fraction > 0 && options.holdout_fraction <= 0.5))
    throw std::invalid_argument("psi selection: the held-out share must be in (0, 0.5], got " + std::to_string(options.holdout_fraction));
  if (inputs.rows() != targets.rows() || inputs.rows() < 20)
    throw std::invalid_argument("psi selection: need at least 20 points with as many targets, got " + std::to_string(inputs.rows()) +
                                " and " + std::to_string(targets.rows()));
  if (options.blocks < 2) throw std::invalid_argument("psi selection: need at least 2 blocks, got " + std::to_string(options.blocks));
  const auto start = std::chrono::steady_clock::now();
  // Block b of the l points is [b l / B, (b + 1) l / B); every (1 / share)-th block is held out.
  const Eigen::Index l = inputs.rows(), B = std::min(options.blocks, l / 2);
  const auto every = std::max<Eigen::Index>(2, static_cast<Eigen::Index>(std::llround(1.0 / options.holdout_fraction)));
  std::vector<Eigen::Index> fit_rows, held_rows;
  for (Eigen::Index b = 0; b < B; ++b)
    for (Eigen::Index i = b * l / B; i < (b + 1) * l / B; ++i) (b % every == every / 2 ? held_rows : fit_rows).push_back(i);
  const Eigen::MatrixXd fit_x = inputs(fit_rows, Eigen::all), fit_y = targets(fit_rows, Eigen::all);
  const Eigen::MatrixXd held_x = inputs(held_rows, Eigen::all), held_y = targets(held_rows, Eigen::all);
  PsiSelection out;
  out.zero_rms = std::sqrt(held_y.squaredNorm() / static_cast<double>(held_y.size()));
  double best = INFINITY;
  for (double c : options.C_grid) {
    svr::TrainOptions o = base;
    o.C = c;
    o.smo.initial_gamma.resize(0, 0);
    svr::TrainReport report;
    for (double e : options.epsilon_grid) {
      o.epsilon = e;
      const svr::Model m = svr::train(fit_x, fit_y, o, &report);
      // The same C: the last epsilon's dual is feasible for this one (the constraints hold C alone).
      o.smo.initial_gamma = report.gamma;
      const Eigen::MatrixXd err = held_y - m.predict_rows(held_x);
      const PsiCandidate cand{c, e, std::sqrt(err.squaredNorm() / static_cast<double>(err.size())), report.support_vectors};
      out.candidates.push_back(cand);
      if (cand.holdout_rms < best) {
        best = cand.holdout_rms;
        out.C = c;
        out.epsilon = e;
      }
    }
  }
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

}  // namespace rigdrive::control
