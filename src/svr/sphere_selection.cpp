#include "sphere_selection.hpp"

#include "bias_set.hpp"
#include "first_order.hpp"
#include "line_meeting_point.hpp"
#include "smo_step.hpp"

#include <algorithm>
#include <cmath>

namespace rigdrive::svr::detail {

SphereSelection::SphereSelection(SmoState& state, double tolerance, const RefusedPairs& refused)
    : BiasSteering(state, tolerance, refused), newton_(state.l) {}

double SphereSelection::select(WorkingPair& pair) {
  const double gap = select_by_scan(pair);
  if (gap < tolerance_) return gap;
  // From a mean of free points the worst row has a partner violating by its distance, gap / 2.
  if (scan_.b_is_free_mean) {
    if (pair.i >= 0) return gap;
    // The worst row found no partner: the general search tries the others in turn.
    return select_from_bias(per_output_bias(state_), pair);
  }
  if (pair.i >= 0 && pair.violation >= 0.25 * gap) return gap;
  return select_without_free_rows(gap, pair);
}

// Three passes of a few flops per row (the first one fused with the last step's gradient update)
// instead of a projection and two directional derivatives per row. Only the worst row is tried.
double SphereSelection::select_by_scan(WorkingPair& pair) {
  SmoState& s = state_;
  const Index d = s.d;
  if (!scan_.valid) {
    scan_.b_is_free_mean = free_point_mean(scan_.b) > 0;
    if (!scan_.b_is_free_mean) {
      const Eigen::VectorXd e = per_output_bias(s);
      scan_.b.assign(e.data(), e.data() + d);
    }
    scan_.measure(s);
  }
  certified_bias_ = scan_.b;
  const double worst = std::sqrt(scan_.worst2);
  const Index wi = scan_.row;
  pair.i = pair.j = -1;
  const double gap = 2.0 * worst;
  if (wi < 0 || worst <= 0.5 * tolerance_) return gap;
  // The partner, by the second-order gain v^2 / eta of the pair's own violation v, the distance
  // between S_i and S_j (for d = 1 that is LIBSVM's up_i - dn_j; the direction from b is only the
  // worst row's steepest, its partner's best direction may differ). The step is never restricted
  // to a direction, so the pair farthest apart for its curvature is the one whose step gains most.
  const float* Ki = s.kernel_row(wi);
  const double Kii = s.cache->diagonal(wi);
  std::vector<double>& base_i = set_scratch_[0];
  std::vector<double>& ray_i = set_scratch_[1];
  for (auto& v : set_scratch_) v.assign(static_cast<std::size_t>(d), 0.0);
  const double radius_i = optimality_set(wi, base_i.data(), ray_i.data());
  const bool ray_at_i = s.at_bound(wi);
  const double threshold = kPartnerFraction * tolerance_;
  double best_gain = -kInf;
  for (const Index j : s.active) {
    if (j == wi) continue;
    const double a = s.curvature(Kii, Ki, j);
    // The pair's violation is at most dist(S_i, b) + dist(b, S_j), and its gain at most that
    // squared over a: a row that cannot beat the best so far is passed over before its sets are
    // measured (most rows lie near b).
    const double reach = worst + scan_.dist[static_cast<std::size_t>(j)];
    if (reach <= threshold || reach * reach <= best_gain * a) continue;
    const double nrm = s.norm(j);
    const double* Gj = s.G(j);
    const double* gj = s.g(j);
    const double radius = radius_i + (nrm == 0 ? s.epsilon : 0.0);
    const double f = nrm == 0 ? 0.0 : s.epsilon / nrm;
    const bool ray_at_j = s.at_bound(j);
    // delta = base_i - base_j; p = delta . ray_i, r = delta . ray_j, c = ray_i . ray_j with
    // ray_j = -G_j / ||G_j||; r and c are accumulated with the sign of G_j and fixed after.
    double dd = 0, pu = 0, rv = 0, c = 0;
    for (Index k = 0; k < d; ++k) {
      const double delta = base_i[k] + gj[k] + f * Gj[k];
      dd += delta * delta;
      pu += delta * ray_i[k];
      rv += delta * Gj[k];
      c += ray_i[k] * Gj[k];
    }
    if (dd <= (radius + threshold) * (radius + threshold)) continue;  // q <= dd: no violation
    const double inv = nrm == 0 ? 0.0 : -1.0 / nrm;
    const double v = std::sqrt(min_ray_gap2(dd, pu, rv * inv, c * inv, ray_at_i, ray_at_j)) - radius;
    if (!(v > threshold)) continue;
    if (!refused_.empty() && refused(wi, j)) continue;
    double gain = v * v / a;  // twice the decrease of the unblocked step t = v / a
    if (ray_at_i && ray_at_j) {
      // Both on their balls: G_i + G_j = s fixes the pair to the lens |u| <= C, |s - u| <= C, of
      // width 2 sqrt(C^2 - |s|^2 / 4). Nearly parallel rows leave it ~0: a first-order violation
      // the pair cannot take. The gain is that of the step the lens allows.
      double s2 = 0;
      const double* Gi = s.G(wi);
      for (Index k = 0; k < d; ++k) s2 += (Gi[k] + Gj[k]) * (Gi[k] + Gj[k]);
      const double t_max = 2.0 * std::sqrt(std::max(0.0, s.C * s.C - 0.25 * s2));
      if (v / a > t_max) gain = 2.0 * v * t_max - a * t_max * t_max;
    }
    if (gain > best_gain) {
      best_gain = gain;
      pair.violation = v;
      pair.j = j;
    }
  }
  if (pair.j >= 0) pair.i = wi;
  return gap;
}

// No row is free and the scan's pair is weak or missing. b was then the last free mean, left
// where the last free row had been, and steering from there stalled (the linear kernel: every row
// on its ball). At the optimum every bound row's ray passes through b, so b is taken where their
// lines meet (line_meeting_point.hpp), improved to the b that minimises the gap (gap_bias.hpp):
// that certifies the state or steers from a better place, and the scans that follow keep it
// until a row is free again. `scan_gap` is the gap the scan measured.
double SphereSelection::select_without_free_rows(double scan_gap, WorkingPair& pair) {
  const std::vector<double> scanned = scan_.b;
  const WorkingPair scan_pair = pair;
  std::vector<double> start = scanned;
  bound_rays_meeting_point(start);  // start untouched when the rays fix no b
  Eigen::VectorXd b = Eigen::Map<const Eigen::VectorXd>(start.data(), state_.d);
  b = gap_minimising_bias(b);
  const double gap = select_from_bias(b, pair);
  if (gap < tolerance_ || pair.i >= 0) {
    scan_.b.assign(b.data(), b.data() + state_.d);
    return gap;
  }
  select_by_set_distance(b, pair);
  if (pair.i >= 0) {
    scan_.b.assign(b.data(), b.data() + state_.d);
    return gap;
  }
  // Nothing from there: the scan's own pair (if any), certified at its own b.
  pair = scan_pair;
  certified_bias_ = scanned;
  return scan_gap;
}

// b = the mean of the free rows' points w_i = -g_i - eps G_i / ||G_i|| (per_output_bias for p = 2
// in one pass: a free row fixes every b_k at w_ik). Returns the number of free rows.
double SphereSelection::free_point_mean(std::vector<double>& b) const {
  const SmoState& s = state_;
  b.assign(static_cast<std::size_t>(s.d), 0.0);
  double count = 0;
  for (const Index i : s.active) {
    const double nrm = s.norm(i);
    if (nrm == 0 || s.at_bound(i)) continue;
    const double* Gi = s.G(i);
    const double* gi = s.g(i);
    const double f = s.epsilon / nrm;
    for (Index k = 0; k < s.d; ++k) b[k] += -gi[k] - f * Gi[k];
    count += 1;
  }
  if (count > 0)
    for (Index k = 0; k < s.d; ++k) b[k] /= count;
  return count;
}

// The point nearest to the lines of the bound rows' rays: at the optimum every one passes through
// b. False (b untouched) when the rays fix no b.
bool SphereSelection::bound_rays_meeting_point(std::vector<double>& b) const {
  const SmoState& s = state_;
  LineMeetingPoint lines(s.d);
  std::vector<double> w(static_cast<std::size_t>(s.d)), n(w.size());
  for (const Index i : s.active) {
    if (!s.at_bound(i)) continue;
    const double inv = s.inverse_norm(i);
    for (Index k = 0; k < s.d; ++k) {
      n[k] = s.G(i)[k] * inv;
      w[k] = -s.g(i)[k] - s.epsilon * n[k];
    }
    lines.add(w.data(), n.data());
  }
  std::vector<double> out(static_cast<std::size_t>(s.d));
  if (!lines.solve(out.data())) return false;
  b = out;
  return true;
}

// Row i's optimality set as base point, radius and ray: the ball of radius eps around -g_i
// (G_i = 0), the point w_i (free), the ray w_i - s n_i (on the ball; its direction -n_i is written
// to `ray`). Returns the radius.
double SphereSelection::optimality_set(Index i, double* base, double* ray) const {
  const SmoState& s = state_;
  const double nrm = s.norm(i);
  const double* Gi = s.G(i);
  const double* gi = s.g(i);
  if (nrm == 0) {
    for (Index k = 0; k < s.d; ++k) base[k] = -gi[k];
    return s.epsilon;
  }
  for (Index k = 0; k < s.d; ++k) {
    base[k] = -gi[k] - s.epsilon * Gi[k] / nrm;
    ray[k] = -Gi[k] / nrm;
  }
  return 0.0;
}

// A row on its ball can only move inward: when the steepest direction points out of the ball (b
// lies beyond the end of the ray S_i), its tangential part is the best feasible direction.
bool SphereSelection::make_tangent(Index i) {
  const double* Gi = state_.G(i);
  const double nrm = state_.norm(i);
  const Index d = state_.d;
  double outward = 0;
  for (Index k = 0; k < d; ++k) outward += direction_[k] * Gi[k] / nrm;
  if (outward <= 0) return true;
  double len2 = 0;
  for (Index k = 0; k < d; ++k) {
    direction_[k] -= outward * Gi[k] / nrm;
    len2 += direction_[k] * direction_[k];
  }
  if (len2 < 1e-12) return false;
  const double len = std::sqrt(len2);
  for (Index k = 0; k < d; ++k) direction_[k] /= len;
  return true;
}

void SphereSelection::update_gradient(const float* Ki, const float* Kj, const double* delta) {
  if (scan_.valid) {
    scan_.update_and_measure(state_, Ki, Kj, delta);
  } else {
    detail::update_gradient(state_, Ki, Kj, delta);
  }
}

Rescue SphereSelection::on_crawl(std::int64_t crawl, std::int64_t iteration) {
  if (!newton_.due(crawl, iteration)) return Rescue::none;
  return rescue();
}

Rescue SphereSelection::rescue() {
  const std::vector<double>& start = certified_bias_.size() == static_cast<std::size_t>(state_.d) ? certified_bias_ : scan_.b;
  Eigen::VectorXd b = Eigen::Map<const Eigen::VectorXd>(start.data(), state_.d);
  if (!newton_.finish(state_, b, tolerance_)) return Rescue::failed;
  certified_bias_.assign(b.data(), b.data() + state_.d);
  scan_.b = certified_bias_;
  scan_.valid = false;
  return Rescue::state;
}

}  // namespace rigdrive::svr::detail
