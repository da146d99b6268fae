#include "bias_steering.hpp"

#include "bias_set.hpp"
#include "first_order.hpp"
#include "gap_bias.hpp"
#include "tangent_cone.hpp"

#include <algorithm>
#include <cmath>
#include <functional>

namespace rigdrive::svr::detail {

Eigen::VectorXd BiasSteering::bias() const {
  if (certified_bias_.empty()) return per_output_bias(state_);
  return Eigen::Map<const Eigen::VectorXd>(certified_bias_.data(), state_.d);
}

bool BiasSteering::refused(Index i, Index j) const {
  return std::find(refused_.begin(), refused_.end(), std::pair{i, j}) != refused_.end();
}

bool BiasSteering::make_tangent(Index i) {
  return project_on_tangent_cone(state_.G(i), state_.d, state_.loss, direction_.data());
}

double BiasSteering::worst_distance(const Eigen::VectorXd& b) const {
  const SmoState& s = state_;
  std::vector<double> pi(static_cast<std::size_t>(s.d));
  double most = 0;
  for (const Index i : s.active)
    most = std::max(most, project_on_bias_set(s.G(i), s.g(i), b.data(), s.d, s.epsilon, s.at_bound(i), s.loss, pi.data()));
  return most;
}

// Searched within 2 worst of `start` (worst = its distance from the farthest set): any set that is
// a point lies within worst of start, so the minimiser lies within 2 worst of it.
Eigen::VectorXd BiasSteering::gap_minimising_bias(const Eigen::VectorXd& start) const {
  const SmoState& s = state_;
  const Index d = s.d;
  const double worst = worst_distance(start);
  Eigen::VectorXd b = start;
  std::vector<double> pi(static_cast<std::size_t>(d)), pi_worst(pi.size());
  const WorstDistance h = [&](const double* at, double* subgradient) {
    double most = 0;
    for (const Index i : s.active) {
      const double dist = project_on_bias_set(s.G(i), s.g(i), at, d, s.epsilon, s.at_bound(i), s.loss, pi.data());
      if (dist > most) {
        most = dist;
        pi_worst = pi;
      }
    }
    for (Index k = 0; k < d; ++k) subgradient[k] = most > 0 ? (at[k] - pi_worst[k]) / most : 0.0;
    return most;
  };
  // 1% of the gap is plenty for a certificate; no b in the ball certifying (its lower bound above
  // half the tolerance) ends the search early, b is then only a better place to steer from.
  minimise_worst_distance(h, d, 2.0 * worst, b.data(), 0.01, 0.0, 0.5 * tolerance_,
                          static_cast<int>(20 * d * (d + 1) + 50));
  return b;
}

// For the rows farthest from b, the nearest points of S_i and each S_j are found by alternating
// projections (linear convergence for polyhedra; 30 rounds are enough to tell a violation of half
// the tolerance), and the pair is judged by its first-order violation along the line between
// them, as the step will take it.
void BiasSteering::select_by_set_distance(const Eigen::VectorXd& b, WorkingPair& pair) {
  SmoState& s = state_;
  const Index d = s.d;
  const LossNorm p = s.loss;
  std::vector<std::pair<double, Index>> far;
  std::vector<double> x(static_cast<std::size_t>(d)), y(x.size()), x0(x.size()), neg(x.size());
  for (const Index i : s.active) {
    const double dist = project_on_bias_set(s.G(i), s.g(i), b.data(), d, s.epsilon, s.at_bound(i), p, x.data());
    if (dist > 0.5 * tolerance_) far.emplace_back(dist, i);
  }
  std::sort(far.begin(), far.end(), std::greater<>());
  if (far.size() > 8) far.resize(8);
  direction_.resize(x.size());
  double best_gain = -kInf;
  for (const auto& [unused, wi] : far) {
    project_on_bias_set(s.G(wi), s.g(wi), b.data(), d, s.epsilon, s.at_bound(wi), p, x0.data());
    const float* Ki = s.kernel_row(wi);
    const double Kii = s.cache->diagonal(wi);
    for (const Index j : s.active) {
      if (j == wi || refused(wi, j)) continue;
      x = x0;
      double apart = 0;
      for (int round = 0; round < 30; ++round) {
        project_on_bias_set(s.G(j), s.g(j), x.data(), d, s.epsilon, s.at_bound(j), p, y.data());
        apart = project_on_bias_set(s.G(wi), s.g(wi), y.data(), d, s.epsilon, s.at_bound(wi), p, x.data());
      }
      if (!(apart > kPartnerFraction * tolerance_)) continue;
      // u from S_j to S_i: G_i += t u, G_j -= t u; both made tangent where on the ball.
      std::vector<double> u(x.size());
      for (Index k = 0; k < d; ++k) u[k] = (x[k] - y[k]) / apart;
      if (s.at_bound(wi) && !project_on_tangent_cone(s.G(wi), d, p, u.data())) continue;
      if (s.at_bound(j)) {
        for (Index k = 0; k < d; ++k) neg[k] = -u[k];
        if (!project_on_tangent_cone(s.G(j), d, p, neg.data())) continue;
        for (Index k = 0; k < d; ++k) u[k] = -neg[k];
      }
      double up_i, dn_j, ignored;
      direction_rates(s, wi, u.data(), up_i, ignored);
      direction_rates(s, j, u.data(), ignored, dn_j);
      const double v = up_i - dn_j;
      if (!(v > kPartnerFraction * tolerance_)) continue;
      const double a = s.curvature(Kii, Ki, j);
      if (v * v / a > best_gain) {
        best_gain = v * v / a;
        pair.violation = v;
        pair.i = wi;
        pair.j = j;
        direction_ = u;
      }
    }
    if (pair.i >= 0) return;
  }
}

double BiasSteering::select_from_bias(const Eigen::VectorXd& b, WorkingPair& pair) {
  SmoState& s = state_;
  const Index d = s.d;
  certified_bias_.assign(b.data(), b.data() + d);
  std::vector<double> pi(static_cast<std::size_t>(d));
  std::vector<std::pair<double, Index>> violators;
  double worst = 0;
  for (const Index i : s.active) {
    const double dist = project_on_bias_set(s.G(i), s.g(i), b.data(), d, s.epsilon, s.at_bound(i), s.loss, pi.data());
    worst = std::max(worst, dist);
    if (dist > 0.5 * tolerance_) violators.emplace_back(dist, i);
  }
  pair.i = pair.j = -1;
  if (violators.empty()) return 2.0 * worst;
  // The worst first; a row whose steepest direction no partner can take is passed over. Usually
  // one of the first few works, so only those are sorted until they all fail.
  std::size_t sorted = std::min<std::size_t>(violators.size(), 8);
  std::partial_sort(violators.begin(), violators.begin() + static_cast<std::ptrdiff_t>(sorted), violators.end(),
                    std::greater<>());
  const double gap = 2.0 * violators.front().first;
  direction_.resize(static_cast<std::size_t>(d));
  for (std::size_t t = 0; t < violators.size() && pair.j < 0; ++t) {
    if (t == sorted) {
      std::sort(violators.begin() + static_cast<std::ptrdiff_t>(sorted), violators.end(), std::greater<>());
      sorted = violators.size();
    }
    const auto [dist, wi] = violators[t];
    project_on_bias_set(s.G(wi), s.g(wi), b.data(), d, s.epsilon, s.at_bound(wi), s.loss, pi.data());
    for (Index k = 0; k < d; ++k) direction_[k] = (pi[k] - b(k)) / dist;
    if (s.at_bound(wi) && !make_tangent(wi)) continue;
    double up_i, unused;
    direction_rates(s, wi, direction_.data(), up_i, unused);
    if (!std::isfinite(up_i)) continue;
    const float* Ki = s.kernel_row(wi);
    const double Kii = s.cache->diagonal(wi);
    double best_gain = -kInf;
    for (const Index j : s.active) {
      if (j == wi || refused(wi, j)) continue;
      double u, dnj;
      direction_rates(s, j, direction_.data(), u, dnj);
      const double v = up_i - dnj;
      if (!(v > kPartnerFraction * tolerance_)) continue;
      const double a = s.curvature(Kii, Ki, j);
      if (v * v / a > best_gain) {
        best_gain = v * v / a;
        pair.violation = v;
        pair.j = j;
      }
    }
    if (pair.j >= 0) pair.i = wi;
  }
  return gap;
}

}  // namespace rigdrive::svr::detail
