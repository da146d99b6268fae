#include "rigdrive/svr/smo.hpp"

#include "bias_set.hpp"
#include "gap_bias.hpp"
#include "kernel_cache.hpp"
#include "line_meeting_point.hpp"
#include "pair_step.hpp"
#include "sphere_newton.hpp"
#include "tangent_cone.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace rigdrive::svr {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kTau = 1e-12;  // LIBSVM's TAU: curvature floor for non-positive-definite pairs
constexpr std::size_t kMaxRefusedPairs = 64;  // bias phase: pairs tried in vain before giving up
// finish_by_newton: the largest dense Newton system, d - 1 unknowns per bound row and d per free
// row (1000: 8 MB and ~0.3 s per factorization; the linear kernel's l = 1000, d = 2 had 970).
constexpr Eigen::Index kMaxNewtonUnknowns = 1000;
// ... and how often per training: a finish whose zero rows still violate leaves the pair steps
// to go on, and a structure not yet the optimum's fails (so does a low-rank kernel's with many
// free rows, whose optimum is not unique: the polynomial kernel of the tests tried 16 times, each
// given up within a few iterations). Doubling the wait after each failure instead took the
// linear kernel's l = 1000, d = 2, seed 6 from 2.4 s to 9.1 s: its sixth try succeeds.
constexpr std::int64_t kMaxNewtonAttempts = 8;
// ... where rows this near zero (relative to C) are zero: a free row's condition r_i = eps G_i /
// ||G_i|| is linear only within ||dG_i|| << ||G_i||, and a row 1e-9 C from zero (a zero row's
// residue) turned its direction, and its residual by 2 eps, at any step length (l = 400, d = 2).
constexpr double kNewtonZero = 1e-6;
// Bias phase: a partner must offer this fraction of the tolerance as first-order violation (a
// smaller one gives steps lost in rounding). For p = 2 the worst row always has a partner offering
// its full distance (b is a mean of the free rows' points). The polyhedral sets give no such
// bound; 0.05 instead of 0.5 did not let them certify either, only made the runs longer (what
// did: exact projections on their sets, the gap-minimising b, the set-distance fallback).
constexpr double kPartnerFraction = 0.5;

double sign(double x) { return x > 0 ? 1.0 : (x < 0 ? -1.0 : 0.0); }

using Index = Eigen::Index;

// p = 2: the squared distance of b from row i's optimality set S_i (bias_set.hpp), given its
// gradient g, Gamma G, ||G|| and 1 / ||G||: a ball of radius eps around -g (G = 0), the point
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
  // (85 % bounded at l = 10000, d = 2): selects, not branches.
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

// The solver's state: everything row-major, row i of G and g at i * d.
class Smo {
 public:
  Smo(const DualProblem& problem, const SmoOptions& options)
      : pr_(problem), opt_(options), l_(problem.size()), n_(problem.inputs.cols()), d_(problem.outputs()),
        C_(problem.C), eps_(problem.epsilon), x_(static_cast<std::size_t>(l_ * n_)),
        y_(static_cast<std::size_t>(l_ * d_)), G_(y_.size(), 0.0), g_(y_.size()), norm_(static_cast<std::size_t>(l_), 0.0),
        inv_norm_(norm_.size(), 0.0),
        up_(y_.size()), dn_(y_.size()), is_active_(static_cast<std::size_t>(l_), true) {
    for (Index i = 0; i < l_; ++i) {
      for (Index k = 0; k < n_; ++k) x_[at(i, k, n_)] = problem.inputs(i, k);
      for (Index k = 0; k < d_; ++k) y_[at(i, k, d_)] = problem.targets(i, k);
    }
    cache_.emplace(x_.data(), l_, n_, problem.kernel, options.cache_mb);
    active_.resize(static_cast<std::size_t>(l_));
    for (Index i = 0; i < l_; ++i) active_[static_cast<std::size_t>(i)] = i;
  }

  SmoResult run();

 private:
  static std::size_t at(Index i, Index k, Index stride) { return static_cast<std::size_t>(i * stride + k); }
  const double* G(Index i) const { return &G_[at(i, 0, d_)]; }
  const double* g(Index i) const { return &g_[at(i, 0, d_)]; }
  // d > 1: the iterative pair solver leaves rows 1e-13 inside their ball; taken as free, such a
  // row's optimality set is a point that a crawl of 1e-14 steps chases for ever. 1e-9 is the same
  // margin optimality_residual (dual.hpp) uses to call a row bounded.
  bool at_bound(Index i) const {
    return norm_[static_cast<std::size_t>(i)] >= C_ * (1 - (d_ == 1 ? 1e-12 : 1e-9));
  }
  bool all_active() const { return static_cast<Index>(active_.size()) == l_; }
  // eta of the pair (i, j) from K_ii and row i: K_ii + K_jj - 2 K_ij, floored at LIBSVM's TAU.
  double curvature(double Kii, const float* Ki, Index j) const {
    const double a = Kii + cache_->diagonal(j) - 2.0 * static_cast<double>(Ki[j]);
    return a <= 0 ? kTau : a;
  }
  void set_norm(Index i) {
    const double nrm = dual_norm(G(i), d_, pr_.loss_norm);
    norm_[static_cast<std::size_t>(i)] = nrm;
    inv_norm_[static_cast<std::size_t>(i)] = nrm > 0 ? 1.0 / nrm : 0.0;
  }

  void warm_start();
  double select_by_bias();
  double select_from_bias(const Eigen::VectorXd& b);
  void select_by_set_distance(const Eigen::VectorXd& b);
  Eigen::VectorXd gap_minimising_bias(const Eigen::VectorXd& start) const;
  double worst_distance(const Eigen::VectorXd& b) const;
  double select_by_bias_two();
  double select_without_free_rows(double scan_gap);
  bool bound_rays_meeting_point(std::vector<double>& b) const;
  double free_point_mean(std::vector<double>& b) const;
  double optimality_set_two(Index i, double* base, double* ray) const;
  void scan_row(Index i);
  template <int D>
  void update_and_scan(const float* Ki, const float* Kj, const double* delta);
  void begin_scan();
  bool tangent_to_ball(Index i);
  void axis_rates(Index i, double* up, double* dn) const;
  void direction_rates(Index i, const double* dir, double& up, double& dn) const;
  // Returns the gap; sets the chosen pair (i_, j_) (or -1 when nothing violates).
  double select();
  void step();
  void snap_to_zero(const double* s, double* u) const;
  void shrink();
  void reconstruct_and_unshrink();
  bool finish_by_newton();
  Eigen::VectorXd bias() const;
  double objective() const;
  Index support_vectors() const {
    return static_cast<Index>(std::count_if(norm_.begin(), norm_.end(), [](double v) { return v > 0; }));
  }

  const DualProblem& pr_;
  const SmoOptions& opt_;
  Index l_, n_, d_;
  double C_, eps_;
  std::vector<double> x_, y_, G_, g_, norm_, inv_norm_;
  std::vector<double> up_, dn_;  // axis rates of the last selection pass, row-major l x d
  std::vector<double> maxup_, mindn_;
  std::vector<Index> argmaxup_;
  bool bias_phase_ = false;  // d > 1: final phase steered by the bias estimate (bias_set.hpp)
  std::vector<double> direction_;
  // Bias phase, p = 2: the distances of the current state from b, measured while the step
  // updates the gradient (one pass instead of three), and the free points' mean for the next b.
  struct {
    std::vector<double> b, next;
    std::vector<double> dist;  // per row, dist(b, S_i) of the last scan
    double next_count = 0;
    bool b_is_free_mean = true;  // false: no free row, b is the last one (or where rays meet)
    double worst2 = 0;
    Index row = -1;
    bool valid = false;
  } scan_;
  std::vector<double> certified_bias_;  // the b of the last bias-phase gap
  std::array<std::vector<double>, 2> set_scratch_;
  std::vector<Index> active_;
  std::vector<bool> is_active_;
  std::optional<detail::KernelRowCache> cache_;
  Index i_ = -1, j_ = -1;
  bool last_step_moved_ = true;
  double violation_ = 0;  // bias phase: first-order violation of the chosen pair
  // Bias phase: pairs whose step did not move since the last move that did. The first-order test
  // can promise a descent the pair cannot take (two rows on their balls with nearly parallel
  // Gamma leave a feasible lens of width ~0 around the tangent direction); the next pair is
  // tried instead of giving up.
  std::vector<std::pair<Index, Index>> refused_;
  double best_bias_gap_ = kInf;
  // Bias phase, p = 1 and infinity: every selection starts from the b that minimises the gap
  // (gap_bias.hpp) instead of bias(); dearer per step (a few evaluations of all distances with
  // the last b as start), but its worst rows have partners where bias()'s often have none.
  bool steer_by_gap_minimum_ = false;
  std::int64_t best_bias_gap_at_ = 0;
  std::int64_t iterations_ = 0;
  std::int64_t bias_phase_from_ = 0;
  std::int64_t newton_finishes_ = 0;  // finish_by_newton() taken
  std::int64_t newton_attempts_ = 0;  // ... and tried (Newton run)
  std::int64_t finish_tried_at_ = 0;
  std::int64_t finish_wait_ = 2 * l_ + 100;  // steps of crawl before a finish_by_newton()
};

// up_k: how fast F falls per unit of G_i += t e_k (negated rate), -inf if that move leaves the
// ball; dn_k: the rate of G_i -= t e_k, +inf if infeasible. A pair (i, j) can descend along e_k
// exactly when up_k(i) > dn_k(j). For d = 1 these are LIBSVM's -y grad f over I_up and I_low.
void Smo::axis_rates(Index i, double* up, double* dn) const {
  const double* Gi = G(i);
  const double* gi = g(i);
  const double nrm = norm_[static_cast<std::size_t>(i)];
  const bool bound = at_bound(i);
  // N'(G; +e_k) and N'(G; -e_k) of the dual norm.
  auto finish = [&](Index k, double dplus, double dminus) {
    up[k] = (bound && dplus > 0) ? -kInf : -(gi[k] + eps_ * dplus);
    dn[k] = (bound && dminus > 0) ? kInf : -gi[k] + eps_ * dminus;
  };
  switch (pr_.loss_norm) {
    case LossNorm::two:
      for (Index k = 0; k < d_; ++k) {
        const double v = nrm > 0 ? Gi[k] / nrm : 1.0;
        finish(k, nrm > 0 ? v : 1.0, nrm > 0 ? -v : 1.0);
      }
      return;
    case LossNorm::infinity:  // q = 1
      for (Index k = 0; k < d_; ++k) {
        const double sg = sign(Gi[k]);
        finish(k, Gi[k] != 0 ? sg : 1.0, Gi[k] != 0 ? -sg : 1.0);
      }
      return;
    case LossNorm::one: {  // q = inf
      if (nrm == 0) {
        for (Index k = 0; k < d_; ++k) finish(k, 1.0, 1.0);
        return;
      }
      Index ties = 0;
      for (Index k = 0; k < d_; ++k) ties += std::abs(Gi[k]) >= nrm * (1 - 1e-14);
      for (Index k = 0; k < d_; ++k) {
        if (std::abs(Gi[k]) >= nrm * (1 - 1e-14)) {
          const double sg = sign(Gi[k]);
          finish(k, ties > 1 ? std::max(sg, 0.0) : sg, ties > 1 ? std::max(-sg, 0.0) : -sg);
        } else {
          finish(k, 0.0, 0.0);
        }
      }
      return;
    }
  }
}

void Smo::direction_rates(Index i, const double* dir, double& up, double& dn) const {
  const double* gi = g(i);
  std::array<double, 16> small{};
  std::vector<double> large;
  double* neg = small.data();
  if (d_ > 16) {
    large.resize(static_cast<std::size_t>(d_));
    neg = large.data();
  }
  for (Index k = 0; k < d_; ++k) neg[k] = -dir[k];
  const double dplus = dual_norm_directional(G(i), dir, d_, pr_.loss_norm);
  const double dminus = dual_norm_directional(G(i), neg, d_, pr_.loss_norm);
  double gd = 0;
  for (Index k = 0; k < d_; ++k) gd += gi[k] * dir[k];
  const bool bound = at_bound(i);
  // A steered direction is tangent to the ball up to rounding; tangent moves are feasible to first order.
  up = (bound && dplus > 1e-12) ? -kInf : -(gd + eps_ * dplus);
  dn = (bound && dminus > 1e-12) ? kInf : -gd + eps_ * dminus;
}

double Smo::select() {
  if (bias_phase_) return select_by_bias();
  maxup_.assign(static_cast<std::size_t>(d_), -kInf);
  mindn_.assign(static_cast<std::size_t>(d_), kInf);
  argmaxup_.assign(static_cast<std::size_t>(d_), -1);
  for (const Index i : active_) {
    double* up = &up_[at(i, 0, d_)];
    double* dn = &dn_[at(i, 0, d_)];
    axis_rates(i, up, dn);
    for (Index k = 0; k < d_; ++k) {
      if (up[k] > maxup_[static_cast<std::size_t>(k)]) {
        maxup_[static_cast<std::size_t>(k)] = up[k];
        argmaxup_[static_cast<std::size_t>(k)] = i;
      }
      mindn_[static_cast<std::size_t>(k)] = std::min(mindn_[static_cast<std::size_t>(k)], dn[k]);
    }
  }
  // The direction with the largest first-order violation picks i (as LIBSVM's Gmax).
  double gap = -kInf;
  Index best_k = 0;
  for (Index k = 0; k < d_; ++k) {
    const double v = maxup_[static_cast<std::size_t>(k)] - mindn_[static_cast<std::size_t>(k)];
    if (v > gap) {
      gap = v;
      best_k = k;
    }
  }
  direction_.assign(static_cast<std::size_t>(d_), 0.0);
  direction_[static_cast<std::size_t>(best_k)] = 1.0;
  Index best_i = argmaxup_[static_cast<std::size_t>(best_k)];
  double best_up = maxup_[static_cast<std::size_t>(best_k)];
  i_ = j_ = -1;
  if (best_i < 0 || !(gap > 0)) return std::max(gap, 0.0);
  // Second order: among j with dn_j < up_i, maximize (up_i - dn_j)^2 / (K_ii + K_jj - 2 K_ij).
  const float* Ki = cache_->row(best_i, active_, all_active());
  const double Kii = cache_->diagonal(best_i);
  double best_gain = -kInf;
  for (const Index j : active_) {
    const double dnj = dn_[at(j, best_k, d_)];
    const double b = best_up - dnj;
    if (!(b > 0) || j == best_i) continue;
    const double a = curvature(Kii, Ki, j);
    const double gain = b * b / a;
    if (gain > best_gain) {
      best_gain = gain;
      j_ = j;
    }
  }
  if (j_ >= 0) i_ = best_i;
  return gap;
}

// A row on its ball can only move inward: when the steepest direction points out of the ball
// (b lies beyond the end of the ray S_i), its tangential part is the best feasible direction.
// p = 2 only (a sphere); false when no tangential part is left.
bool Smo::tangent_to_ball(Index i) {
  const double* Gi = G(i);
  const double nrm = norm_[static_cast<std::size_t>(i)];
  double outward = 0;
  for (Index k = 0; k < d_; ++k) outward += direction_[k] * Gi[k] / nrm;
  if (outward <= 0) return true;
  double len2 = 0;
  for (Index k = 0; k < d_; ++k) {
    direction_[k] -= outward * Gi[k] / nrm;
    len2 += direction_[k] * direction_[k];
  }
  if (len2 < 1e-12) return false;
  const double len = std::sqrt(len2);
  for (Index k = 0; k < d_; ++k) direction_[k] /= len;
  return true;
}

// The bias phase for p = 2 when no row is free and the scan's pair is weak or missing. b was then
// the last free mean, left where the last free row had been, and the gap was measured and the
// pairs steered from there: the linear kernel (a linear fit of a nonlinear function, every row on
// its ball) stalled at a gap of 0.1 .. 1.5 at tol 1e-4. At the optimum every bound row's ray
// passes through b, so b is taken where their lines meet (line_meeting_point.hpp), improved to
// the b that minimises the gap (gap_bias.hpp, as for p = 1 and infinity): that certifies the
// state or steers from a better place, and the scans that follow keep it until a row is free
// again. `scan_gap` is the gap the scan measured. Only where no row is free: with the RBF kernel
// that is the first ~600 steps (l = 4000), where the lines' b from every step cost 100 iterations.
double Smo::select_without_free_rows(double scan_gap) {
  const std::vector<double> scanned = scan_.b;
  const Index i = i_, j = j_;
  const double v = violation_;
  std::vector<double> start = scanned;
  bound_rays_meeting_point(start);  // start untouched when the rays fix no b
  Eigen::VectorXd b = Eigen::Map<const Eigen::VectorXd>(start.data(), d_);
  b = gap_minimising_bias(b);
  const double gap = select_from_bias(b);
  if (gap < opt_.tolerance || i_ >= 0) {
    scan_.b.assign(b.data(), b.data() + d_);
    return gap;
  }
  select_by_set_distance(b);
  if (i_ >= 0) {
    scan_.b.assign(b.data(), b.data() + d_);
    return gap;
  }
  // Nothing from there: the scan's own pair (if any), certified at its own b.
  i_ = i;
  j_ = j;
  violation_ = v;
  certified_bias_ = scanned;
  return scan_gap;
}

// Final phase for d > 1. With b the current bias estimate, the row farthest from b in the sense of
// its optimality set S_i moves along the steepest direction pi_i - b (pi_i the projection of b on
// S_i); its partner is chosen by the same second-order rule along that direction. The gap is
// 2 max_i dist(b, S_i): zero exactly at an optimum, and LIBSVM's gap for d = 1.
double Smo::select_by_bias() {
  if (pr_.loss_norm == LossNorm::two) {
    const double gap = select_by_bias_two();
    if (gap < opt_.tolerance) return gap;
    // From a mean of free points the worst row has a partner violating by its distance, gap / 2.
    if (scan_.b_is_free_mean) {
      if (i_ >= 0) return gap;
      // The worst row found no partner: the general search below tries the others in turn.
      return select_from_bias(bias());
    }
    if (i_ >= 0 && violation_ >= 0.25 * gap) return gap;
    return select_without_free_rows(gap);
  }
  Eigen::VectorXd b = bias();
  if (steer_by_gap_minimum_) {
    // Start from the better of bias() and the last b: one step moves the sets little.
    if (certified_bias_.size() == static_cast<std::size_t>(d_)) {
      const Eigen::VectorXd last = Eigen::Map<const Eigen::VectorXd>(certified_bias_.data(), d_);
      if (worst_distance(last) < worst_distance(b)) b = last;
    }
    b = gap_minimising_bias(b);
  }
  const double gap = select_from_bias(b);
  if (i_ >= 0 || gap < opt_.tolerance) return gap;
  // p = 1, infinity: no pair from b. If b came from bias(), whose gap can be twice the smallest
  // (gap_bias.hpp), the b that minimises the gap either certifies the state as it is or steers
  // the pair search from a better place; if none is found from there either, the pair whose sets
  // lie farthest apart.
  const Eigen::VectorXd best = gap_minimising_bias(b);
  const double best_gap = select_from_bias(best);
  if (i_ < 0 && best_gap >= opt_.tolerance) select_by_set_distance(best);
  return best_gap;
}

double Smo::worst_distance(const Eigen::VectorXd& b) const {
  std::vector<double> pi(static_cast<std::size_t>(d_));
  double most = 0;
  for (const Index i : active_)
    most = std::max(most, detail::project_on_bias_set(G(i), g(i), b.data(), d_, eps_, at_bound(i), pr_.loss_norm, pi.data()));
  return most;
}

// The b that minimises max_i dist(b, S_i), searched within 2 worst of `start` (worst = its
// distance from the farthest set): any set that is a point lies within worst of start, so the
// minimiser lies within 2 worst of it.
Eigen::VectorXd Smo::gap_minimising_bias(const Eigen::VectorXd& start) const {
  const double worst = worst_distance(start);
  Eigen::VectorXd b = start;
  std::vector<double> pi(static_cast<std::size_t>(d_)), pi_worst(pi.size());
  const detail::WorstDistance h = [&](const double* at, double* subgradient) {
    double most = 0;
    for (const Index i : active_) {
      const double dist = detail::project_on_bias_set(G(i), g(i), at, d_, eps_, at_bound(i), pr_.loss_norm, pi.data());
      if (dist > most) {
        most = dist;
        pi_worst = pi;
      }
    }
    for (Index k = 0; k < d_; ++k) subgradient[k] = most > 0 ? (at[k] - pi_worst[k]) / most : 0.0;
    return most;
  };
  // 1% of the gap is plenty for a certificate; no b in the ball certifying (its lower bound above
  // half the tolerance) ends the search early, b is then only a better place to steer from.
  detail::minimise_worst_distance(h, d_, 2.0 * worst, b.data(), 0.01, 0.0, 0.5 * opt_.tolerance,
                                  static_cast<int>(20 * d_ * (d_ + 1) + 50));
  return b;
}

// Last resort for p = 1 and infinity: no row far from b has a partner along its own steepest
// direction, yet two sets can still lie apart along another (seen: 2.8e-4 apart at a gap of
// 3.4e-4, tol 1e-4). For the rows farthest from b, the nearest points of S_i and each S_j are
// found by alternating projections (linear convergence for polyhedra; 30 rounds are enough to
// tell a violation of half the tolerance), and the pair is judged by its first-order violation
// along the line between them, as the step will take it.
void Smo::select_by_set_distance(const Eigen::VectorXd& b) {
  std::vector<std::pair<double, Index>> far;
  std::vector<double> x(static_cast<std::size_t>(d_)), y(x.size()), x0(x.size()), neg(x.size());
  for (const Index i : active_) {
    const double dist = detail::project_on_bias_set(G(i), g(i), b.data(), d_, eps_, at_bound(i), pr_.loss_norm, x.data());
    if (dist > 0.5 * opt_.tolerance) far.emplace_back(dist, i);
  }
  std::sort(far.begin(), far.end(), std::greater<>());
  if (far.size() > 8) far.resize(8);
  direction_.resize(x.size());
  double best_gain = -kInf;
  for (const auto& [unused, wi] : far) {
    detail::project_on_bias_set(G(wi), g(wi), b.data(), d_, eps_, at_bound(wi), pr_.loss_norm, x0.data());
    const float* Ki = cache_->row(wi, active_, all_active());
    const double Kii = cache_->diagonal(wi);
    for (const Index j : active_) {
      if (j == wi || std::find(refused_.begin(), refused_.end(), std::pair{wi, j}) != refused_.end()) continue;
      x = x0;
      double apart = 0;
      for (int round = 0; round < 30; ++round) {
        detail::project_on_bias_set(G(j), g(j), x.data(), d_, eps_, at_bound(j), pr_.loss_norm, y.data());
        apart = detail::project_on_bias_set(G(wi), g(wi), y.data(), d_, eps_, at_bound(wi), pr_.loss_norm, x.data());
      }
      if (!(apart > kPartnerFraction * opt_.tolerance)) continue;
      // u from S_j to S_i: G_i += t u, G_j -= t u; both made tangent where on the ball.
      std::vector<double> u(x.size());
      for (Index k = 0; k < d_; ++k) u[k] = (x[k] - y[k]) / apart;
      if (at_bound(wi) && !detail::project_on_tangent_cone(G(wi), d_, pr_.loss_norm, u.data())) continue;
      if (at_bound(j)) {
        for (Index k = 0; k < d_; ++k) neg[k] = -u[k];
        if (!detail::project_on_tangent_cone(G(j), d_, pr_.loss_norm, neg.data())) continue;
        for (Index k = 0; k < d_; ++k) u[k] = -neg[k];
      }
      double up_i, dn_j, ignored;
      direction_rates(wi, u.data(), up_i, ignored);
      direction_rates(j, u.data(), ignored, dn_j);
      const double v = up_i - dn_j;
      if (!(v > kPartnerFraction * opt_.tolerance)) continue;
      const double a = curvature(Kii, Ki, j);
      if (v * v / a > best_gain) {
        best_gain = v * v / a;
        violation_ = v;
        i_ = wi;
        j_ = j;
        direction_ = u;
      }
    }
    if (i_ >= 0) return;
  }
}

// The general selection from a given b: the worst row by its distance from b, its partner by the
// second-order rule along the worst row's steepest direction; the gap is 2 max_i dist(b, S_i)
// and b becomes the certified one.
double Smo::select_from_bias(const Eigen::VectorXd& b) {
  certified_bias_.assign(b.data(), b.data() + d_);
  std::vector<double> pi(static_cast<std::size_t>(d_));
  std::vector<std::pair<double, Index>> violators;
  double worst = 0;
  for (const Index i : active_) {
    const double dist = detail::project_on_bias_set(G(i), g(i), b.data(), d_, eps_, at_bound(i), pr_.loss_norm, pi.data());
    worst = std::max(worst, dist);
    if (dist > 0.5 * opt_.tolerance) violators.emplace_back(dist, i);
  }
  i_ = j_ = -1;
  if (violators.empty()) return 2.0 * worst;
  // The worst first; a row whose steepest direction no partner can take is passed over. Usually
  // one of the first few works, so only those are sorted until they all fail.
  std::size_t sorted = std::min<std::size_t>(violators.size(), 8);
  std::partial_sort(violators.begin(), violators.begin() + static_cast<std::ptrdiff_t>(sorted), violators.end(),
                    std::greater<>());
  const double gap = 2.0 * violators.front().first;
  direction_.resize(static_cast<std::size_t>(d_));
  for (std::size_t t = 0; t < violators.size() && j_ < 0; ++t) {
    if (t == sorted) {
      std::sort(violators.begin() + static_cast<std::ptrdiff_t>(sorted), violators.end(), std::greater<>());
      sorted = violators.size();
    }
    const auto [dist, wi] = violators[t];
    detail::project_on_bias_set(G(wi), g(wi), b.data(), d_, eps_, at_bound(wi), pr_.loss_norm, pi.data());
    for (Index k = 0; k < d_; ++k) direction_[k] = (pi[k] - b(k)) / dist;
    if (at_bound(wi) && pr_.loss_norm == LossNorm::two && !tangent_to_ball(wi)) continue;
    if (at_bound(wi) && pr_.loss_norm != LossNorm::two &&
        !detail::project_on_tangent_cone(G(wi), d_, pr_.loss_norm, direction_.data()))
      continue;
    double up_i, unused;
    direction_rates(wi, direction_.data(), up_i, unused);
    if (!std::isfinite(up_i)) continue;
    const float* Ki = cache_->row(wi, active_, all_active());
    const double Kii = cache_->diagonal(wi);
    double best_gain = -kInf;
    for (const Index j : active_) {
      if (j == wi || std::find(refused_.begin(), refused_.end(), std::pair{wi, j}) != refused_.end()) continue;
      double u, dnj;
      direction_rates(j, direction_.data(), u, dnj);
      const double v = up_i - dnj;
      if (!(v > kPartnerFraction * opt_.tolerance)) continue;
      const double a = curvature(Kii, Ki, j);
      if (v * v / a > best_gain) {
        best_gain = v * v / a;
        violation_ = v;
        j_ = j;
      }
    }
    if (j_ >= 0) i_ = wi;
  }
  return gap;
}

// b for p = 2: the mean of the free rows' points w_i = -g_i - eps G_i / ||G_i|| (bias() for
// p = 2 in one pass: a free row fixes every b_k at w_ik). Returns the number of free rows.
double Smo::free_point_mean(std::vector<double>& b) const {
  b.assign(static_cast<std::size_t>(d_), 0.0);
  double count = 0;
  for (const Index i : active_) {
    const double nrm = norm_[static_cast<std::size_t>(i)];
    if (nrm == 0 || at_bound(i)) continue;
    const double* Gi = G(i);
    const double* gi = g(i);
    const double f = eps_ / nrm;
    for (Index k = 0; k < d_; ++k) b[k] += -gi[k] - f * Gi[k];
    count += 1;
  }
  if (count > 0)
    for (Index k = 0; k < d_; ++k) b[k] /= count;
  return count;
}

// The point nearest to the lines of the bound rows' rays (line_meeting_point.hpp): at the optimum
// every one passes through b. False (b untouched) when the rays fix no b.
bool Smo::bound_rays_meeting_point(std::vector<double>& b) const {
  detail::LineMeetingPoint lines(d_);
  std::vector<double> w(static_cast<std::size_t>(d_)), n(w.size());
  for (const Index i : active_) {
    if (!at_bound(i)) continue;
    const double inv = inv_norm_[static_cast<std::size_t>(i)];
    for (Index k = 0; k < d_; ++k) {
      n[k] = G(i)[k] * inv;
      w[k] = -g(i)[k] - eps_ * n[k];
    }
    lines.add(w.data(), n.data());
  }
  std::vector<double> out(static_cast<std::size_t>(d_));
  if (!lines.solve(out.data())) return false;
  b = out;
  return true;
}

// Row i's optimality set for p = 2 (bias_set.hpp) as base point, radius and ray: the ball of
// radius eps around -g_i (G_i = 0), the point w_i = -g_i - eps n_i (free), the ray w_i - s n_i,
// s >= 0 (on the ball; the ray's direction -n_i is written to `ray`). Returns the radius.
double Smo::optimality_set_two(Index i, double* base, double* ray) const {
  const double nrm = norm_[static_cast<std::size_t>(i)];
  const double* Gi = G(i);
  const double* gi = g(i);
  if (nrm == 0) {
    for (Index k = 0; k < d_; ++k) base[k] = -gi[k];
    return eps_;
  }
  for (Index k = 0; k < d_; ++k) {
    base[k] = -gi[k] - eps_ * Gi[k] / nrm;
    ray[k] = -Gi[k] / nrm;
  }
  return 0.0;
}

// The bias phase for p = 2, where every optimality set has a closed form (bias_set.hpp): a ball
// of radius eps around -g_i (G_i = 0), the point w_i (free), the ray w_i - s n_i, s >= 0 (on the
// ball, n_i = G_i / ||G_i||). The same rule as select_by_bias, in three passes of a few flops per
// row instead of a projection and two directional derivatives per row: it is the inner loop of
// the final phase, which takes most of the iterations for d > 1. Only the worst row is tried;
// when it has no partner, select_by_bias falls back to trying the others.
double Smo::select_by_bias_two() {
  if (!scan_.valid) {
    // A full pass; afterwards every step measures the next state as it updates the gradient.
    scan_.b_is_free_mean = free_point_mean(scan_.b) > 0;
    if (!scan_.b_is_free_mean) {
      const Eigen::VectorXd e = bias();
      scan_.b.assign(e.data(), e.data() + d_);
    }
    scan_.worst2 = 0;
    scan_.row = -1;
    scan_.next.assign(static_cast<std::size_t>(d_), 0.0);
    scan_.next_count = 0;
    scan_.dist.resize(static_cast<std::size_t>(l_));
    for (const Index i : active_) scan_row(i);
    scan_.valid = true;
  }
  certified_bias_ = scan_.b;
  const double worst = std::sqrt(scan_.worst2);
  const Index wi = scan_.row;
  i_ = j_ = -1;
  const double gap = 2.0 * worst;
  if (wi < 0 || worst <= 0.5 * opt_.tolerance) return gap;
  // Pass 2: the partner, by the second-order gain v^2 / eta of the pair's own violation v, the
  // distance between S_i and S_j (for d = 1 that is LIBSVM's up_i - dn_j; the direction from b is
  // only the worst row's steepest, its partner's best direction may differ). The step is never
  // restricted to a direction, so the pair that is farthest apart for its curvature is the one
  // whose exact step gains most.
  const float* Ki = cache_->row(wi, active_, all_active());
  const double Kii = cache_->diagonal(wi);
  std::vector<double>& base_i = set_scratch_[0];
  std::vector<double>& ray_i = set_scratch_[1];
  for (auto& v : set_scratch_) v.assign(static_cast<std::size_t>(d_), 0.0);
  const double radius_i = optimality_set_two(wi, base_i.data(), ray_i.data());
  const bool ray_at_i = at_bound(wi);
  const double threshold = kPartnerFraction * opt_.tolerance;
  double best_gain = -kInf;
  for (const Index j : active_) {
    if (j == wi) continue;
    const double a = curvature(Kii, Ki, j);
    // The pair's violation is at most dist(S_i, b) + dist(b, S_j), and its gain at most that
    // squared over a: a row that cannot beat the best so far is passed over before its sets are
    // measured. Half the solver's time went to measuring them (perf, l = 4000, d = 2), most of it
    // for rows already near b.
    const double reach = worst + scan_.dist[static_cast<std::size_t>(j)];
    if (reach <= threshold || reach * reach <= best_gain * a) continue;
    const double nrm = norm_[static_cast<std::size_t>(j)];
    const double* Gj = G(j);
    const double* gj = g(j);
    const double radius = radius_i + (nrm == 0 ? eps_ : 0.0);
    const double f = nrm == 0 ? 0.0 : eps_ / nrm;
    const bool ray_at_j = at_bound(j);
    // delta = base_i - base_j; p = delta . ray_i, r = delta . ray_j, c = ray_i . ray_j with
    // ray_j = -G_j / ||G_j||; r and c are accumulated with the sign of G_j and fixed after.
    double dd = 0, pu = 0, rv = 0, c = 0;
    for (Index k = 0; k < d_; ++k) {
      const double delta = base_i[k] + gj[k] + f * Gj[k];
      dd += delta * delta;
      pu += delta * ray_i[k];
      rv += delta * Gj[k];
      c += ray_i[k] * Gj[k];
    }
    if (dd <= (radius + threshold) * (radius + threshold)) continue;  // q <= dd: no violation
    const double inv = nrm == 0 ? 0.0 : -1.0 / nrm;
    const double v = std::sqrt(detail::min_ray_gap2(dd, pu, rv * inv, c * inv, ray_at_i, ray_at_j)) - radius;
    if (!(v > threshold)) continue;
    if (!refused_.empty() && std::find(refused_.begin(), refused_.end(), std::pair{wi, j}) != refused_.end()) continue;
    double gain = v * v / a;  // twice the decrease of the unblocked step t = v / a
    if (ray_at_i && ray_at_j) {
      // Both on their balls: G_i + G_j = s fixes the pair to the lens |u| <= C, |s - u| <= C,
      // of width 2 sqrt(C^2 - |s|^2 / 4). Nearly parallel rows leave it ~0: a first-order
      // violation the pair cannot take (l = 10000, d = 2: 48000 of 113000 steps were such, each
      // moving 1e-9 of the way). The gain is that of the step the lens allows.
      double s2 = 0;
      const double* Gi = G(wi);
      for (Index k = 0; k < d_; ++k) s2 += (Gi[k] + Gj[k]) * (Gi[k] + Gj[k]);
      const double t_max = 2.0 * std::sqrt(std::max(0.0, C_ * C_ - 0.25 * s2));
      if (v / a > t_max) gain = 2.0 * v * t_max - a * t_max * t_max;
    }
    if (gain > best_gain) {
      best_gain = gain;
      violation_ = v;
      j_ = j;
    }
  }
  if (j_ >= 0) i_ = wi;
  return gap;
}

// Row i's distance from scan_.b into the scan's worst; its point into the next mean. Inline and
// without divisions (1 / ||G_i|| is kept beside the norm): it runs for every row after every step,
// and was the solver's largest cost once the partner search was pruned (perf, l = 4000, d = 2).
inline void Smo::scan_row(Index i) {
  const auto ui = static_cast<std::size_t>(i);
  const double dist2 = set_distance2<0>(scan_.b.data(), g(i), G(i), norm_[ui], inv_norm_[ui], at_bound(i), eps_, d_,
                                        scan_.next.data(), scan_.next_count);
  scan_.dist[ui] = std::sqrt(dist2);
  if (dist2 > scan_.worst2) {
    scan_.worst2 = dist2;
    scan_.row = i;
  }
}

// The iterative pair solver (d > 1) reaches G = 0 only up to rounding, and s - u leaves residues
// like 1e-19 where G_j should vanish. Such a row would count as a free support vector whose
// direction G / ||G|| is noise: its optimality set becomes a spurious point, the bias phase
// steers by it and stalls (the pair step rightly refuses to move). Rows that small are zero.
void Smo::snap_to_zero(const double* s, double* u) const {
  const double tiny = 1e-12 * C_;
  std::array<double, 16> small{};
  std::vector<double> large;
  double* rest = small.data();
  if (d_ > 16) {
    large.resize(static_cast<std::size_t>(d_));
    rest = large.data();
  }
  for (Index k = 0; k < d_; ++k) rest[k] = s[k] - u[k];
  if (dual_norm(u, d_, pr_.loss_norm) <= tiny) {
    for (Index k = 0; k < d_; ++k) u[k] = 0.0;
  } else if (dual_norm(rest, d_, pr_.loss_norm) <= tiny) {
    for (Index k = 0; k < d_; ++k) u[k] = s[k];
  }
}

void Smo::step() {
  const Index i = i_, j = j_;
  const float* Ki = cache_->row(i, active_, all_active());
  const float* Kj = cache_->row(j, active_, all_active());
  const double eta = curvature(cache_->diagonal(i), Ki, j);
  std::vector<double> c(static_cast<std::size_t>(d_)), s(c.size()), u(c.size()), delta(c.size());
  for (Index k = 0; k < d_; ++k) {
    c[k] = G(i)[k] - (g(i)[k] - g(j)[k]) / eta;
    s[k] = G(i)[k] + G(j)[k];
  }
  detail::PairProblem sub{c.data(), s.data(), G(i), d_, eta, eps_, C_, pr_.loss_norm};
  const double decrease = detail::solve_pair(sub, u.data());
  if (d_ > 1) snap_to_zero(s.data(), u.data());
  bool moved = false;
  for (Index k = 0; k < d_; ++k) {
    delta[k] = u[k] - G(i)[k];
    moved = moved || delta[k] != 0;
    G_[at(i, k, d_)] = u[k];
    G_[at(j, k, d_)] = s[k] - u[k];
  }
  set_norm(i);
  set_norm(j);
  // A decrease at rounding level is no progress: the selection would pick the same pair forever.
  last_step_moved_ = moved && decrease > 1e-16 * (1.0 + std::abs(eps_) + C_);
  // Bias phase: the pair was chosen for a first-order violation v, worth ~v^2 / eta unblocked. A
  // step a billion times smaller was blocked by a ball (a crawl along it, not progress).
  if (bias_phase_ && decrease <= 1e-9 * std::min(violation_ * violation_ / eta, violation_ * C_))
    last_step_moved_ = false;
  if (!moved) return;
  const bool scan = bias_phase_ && pr_.loss_norm == LossNorm::two && scan_.valid;
  if (scan) begin_scan();
  if (scan && d_ >= 2 && d_ <= 4) {
    switch (d_) {
      case 2: update_and_scan<2>(Ki, Kj, delta.data()); break;
      case 3: update_and_scan<3>(Ki, Kj, delta.data()); break;
      default: update_and_scan<4>(Ki, Kj, delta.data()); break;
    }
    return;
  }
  for (const Index t : active_) {
    const double w = static_cast<double>(Ki[t]) - static_cast<double>(Kj[t]);
    double* gt = &g_[at(t, 0, d_)];
    for (Index k = 0; k < d_; ++k) gt[k] += w * delta[k];
    if (scan) scan_row(t);
  }
}

// step()'s gradient update fused with scan_row, for a few outputs known at compile time: the
// loop over every row after every step was the solver's largest cost at l = 10000, d = 2 (perf:
// more than the kernel rows' matrix-vector products). With D fixed the per-output loops unroll
// and the scan's accumulators stay in registers (as members they were reloaded after every
// store to the gradient, which might alias them). The same arithmetic as scan_row.
template <int D>
void Smo::update_and_scan(const float* Ki, const float* Kj, const double* delta) {
  std::array<double, D> bk{}, dk{}, next{};
  for (int k = 0; k < D; ++k) {
    bk[k] = scan_.b[static_cast<std::size_t>(k)];
    dk[k] = delta[k];
  }
  const double eps = eps_;
  const double on_ball = C_ * (1 - 1e-9);  // at_bound for d > 1
  double* g = g_.data();
  const double* Gm = G_.data();
  const double* nrm = norm_.data();
  const double* inv_nrm = inv_norm_.data();
  double* dist = scan_.dist.data();
  double next_count = 0, worst2 = 0;
  Index row = -1;
  for (const Index t : active_) {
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
  for (int k = 0; k < D; ++k) scan_.next[static_cast<std::size_t>(k)] = next[k];
  scan_.next_count = next_count;
  scan_.worst2 = worst2;
  scan_.row = row;
}

// The fused scan of the bias phase (p = 2): the state after a step is measured from the mean of
// the free points before it. Any b certifies (the gap 2 max_i dist(b, S_i) is zero exactly at an
// optimum for the right b), so the one-step lag costs nothing but a slightly staler steering.
void Smo::begin_scan() {
  scan_.b_is_free_mean = scan_.next_count > 0;
  if (scan_.next_count > 0) {
    for (Index k = 0; k < d_; ++k) scan_.b[k] = scan_.next[k] / scan_.next_count;
  }  // else: no free row, keep the last b (select_without_free_rows may have placed it)
  scan_.next.assign(static_cast<std::size_t>(d_), 0.0);
  scan_.next_count = 0;
  scan_.worst2 = 0;
  scan_.row = -1;
}

// LIBSVM's rule: a row at a bound (G_i = 0 or on the ball) that cannot take part in any violating
// pair against the current extremes is set aside until the final re-check.
void Smo::shrink() {
  std::vector<Index> keep;
  keep.reserve(active_.size());
  for (const Index i : active_) {
    const double nrm = norm_[static_cast<std::size_t>(i)];
    bool out = nrm == 0 || at_bound(i);
    for (Index k = 0; out && k < d_; ++k) {
      out = up_[at(i, k, d_)] < mindn_[static_cast<std::size_t>(k)] &&
            dn_[at(i, k, d_)] > maxup_[static_cast<std::size_t>(k)];
    }
    if (out) {
      is_active_[static_cast<std::size_t>(i)] = false;
    } else {
      keep.push_back(i);
    }
  }
  if (keep.size() >= 2) {
    active_.swap(keep);
    cache_->shrink_active_set(active_);
  } else {
    for (const Index i : active_) is_active_[static_cast<std::size_t>(i)] = true;
  }
}

void Smo::reconstruct_and_unshrink() {
  scan_.valid = false;
  // The rows brought back may violate more than the best gap seen: the stall guard counts anew.
  best_bias_gap_ = kInf;
  best_bias_gap_at_ = iterations_;
  if (!all_active()) {
    std::vector<Index> svs;
    for (Index j = 0; j < l_; ++j)
      if (norm_[static_cast<std::size_t>(j)] > 0) svs.push_back(j);
    std::vector<Index> rows;
    for (Index i = 0; i < l_; ++i)
      if (!is_active_[static_cast<std::size_t>(i)]) rows.push_back(i);
    std::vector<double> weights(svs.size() * static_cast<std::size_t>(d_)), grad(rows.size() * static_cast<std::size_t>(d_));
    for (std::size_t c = 0; c < svs.size(); ++c)
      for (Index k = 0; k < d_; ++k) weights[c * static_cast<std::size_t>(d_) + k] = G(svs[c])[k];
    for (std::size_t r = 0; r < rows.size(); ++r)
      for (Index k = 0; k < d_; ++k) grad[r * static_cast<std::size_t>(d_) + k] = -y_[at(rows[r], k, d_)];
    cache_->add_products(rows, svs, weights.data(), d_, grad.data());
    for (std::size_t r = 0; r < rows.size(); ++r)
      for (Index k = 0; k < d_; ++k) g_[at(rows[r], k, d_)] = grad[r * static_cast<std::size_t>(d_) + k];
  }
  active_.resize(static_cast<std::size_t>(l_));
  for (Index i = 0; i < l_; ++i) active_[static_cast<std::size_t>(i)] = i;
  std::fill(is_active_.begin(), is_active_.end(), true);
  cache_->grow_active_set();
}

// Newton's method for the active structure the steps have reached (sphere_newton.hpp), p = 2:
// the bias phase's finish where its steps stall. A dense system in the bound rows' angles and the
// free rows' entries, so only for up to kMaxNewtonUnknowns of them. True when it moved to a state
// no worse than the last; the state is kept as it was otherwise.
bool Smo::finish_by_newton() {
  if (!all_active() || newton_attempts_ >= kMaxNewtonAttempts) return false;
  std::vector<Index> rows, free_rows, all(static_cast<std::size_t>(l_));
  for (Index i = 0; i < l_; ++i) {
    all[static_cast<std::size_t>(i)] = i;
    if (at_bound(i)) {
      rows.push_back(i);
    } else if (norm_[static_cast<std::size_t>(i)] > kNewtonZero * C_) {
      free_rows.push_back(i);
    }
  }
  const auto bound = static_cast<Index>(rows.size());
  rows.insert(rows.end(), free_rows.begin(), free_rows.end());
  const auto m = static_cast<Index>(rows.size());
  if (m < 2 || bound * (d_ - 1) + (m - bound) * d_ > kMaxNewtonUnknowns) return false;
  ++newton_attempts_;
  const Eigen::MatrixXd K = cache_->block(rows, rows);
  Eigen::MatrixXd Y(m, d_), Gm(m, d_);
  for (Index r = 0; r < m; ++r) {
    const Index i = rows[static_cast<std::size_t>(r)];
    for (Index k = 0; k < d_; ++k) {
      Y(r, k) = y_[at(i, k, d_)];
      Gm(r, k) = G(i)[k];
    }
  }
  Eigen::VectorXd b = Eigen::Map<const Eigen::VectorXd>(
      (certified_bias_.size() == static_cast<std::size_t>(d_) ? certified_bias_ : scan_.b).data(), d_);
  const detail::SphereNewtonResult res =
      detail::solve_on_spheres(K, Y, C_, eps_, bound, Gm, b, 1e-3 * opt_.tolerance);
  if (!res.converged) return false;
  // sum_i G_i = 0 exactly, not to Newton's 1e-15: what is left goes to the row it shortens most.
  const Eigen::RowVectorXd sum = Gm.colwise().sum();
  Index absorber = 0;
  for (Index r = 1; r < m; ++r)
    if (Gm.row(r).dot(sum) / Gm.row(r).norm() > Gm.row(absorber).dot(sum) / Gm.row(absorber).norm()) absorber = r;
  Gm.row(absorber) -= sum;
  if (Gm.row(absorber).norm() > C_ * (1 + 1e-12)) return false;
  const std::vector<double> G_before = G_, g_before = g_, norm_before = norm_, inv_before = inv_norm_;
  const double f_before = objective();
  std::fill(G_.begin(), G_.end(), 0.0);
  std::vector<double> weights(static_cast<std::size_t>(m * d_));
  for (Index r = 0; r < m; ++r)
    for (Index k = 0; k < d_; ++k) {
      G_[at(rows[static_cast<std::size_t>(r)], k, d_)] = Gm(r, k);
      weights[static_cast<std::size_t>(r * d_ + k)] = Gm(r, k);
    }
  for (Index i = 0; i < l_; ++i)
    for (Index k = 0; k < d_; ++k) g_[at(i, k, d_)] = -y_[at(i, k, d_)];
  cache_->add_products(all, rows, weights.data(), d_, g_.data());
  for (Index i = 0; i < l_; ++i) set_norm(i);
  if (objective() > f_before + 1e-12 * (1.0 + std::abs(f_before))) {
    G_ = G_before;
    g_ = g_before;
    norm_ = norm_before;
    inv_norm_ = inv_before;
    return false;
  }
  certified_bias_.assign(b.data(), b.data() + d_);
  scan_.b = certified_bias_;
  scan_.valid = false;
  refused_.clear();
  ++newton_finishes_;
  return true;
}

void Smo::warm_start() {
  for (Index i = 0; i < l_; ++i)
    for (Index k = 0; k < d_; ++k) g_[at(i, k, d_)] = -y_[at(i, k, d_)];
  const Eigen::MatrixXd& G0 = opt_.initial_gamma;
  if (G0.size() == 0) return;
  if (G0.rows() > l_ || G0.cols() != d_)
    throw std::invalid_argument("svr warm start: initial Gamma is " + std::to_string(G0.rows()) + " x " +
                                std::to_string(G0.cols()) + ", expected at most " + std::to_string(l_) +
                                " rows and " + std::to_string(d_) + " columns");
  if (!G0.allFinite()) throw std::invalid_argument("svr warm start: initial Gamma has NaN or Inf");
  const Eigen::VectorXd sum = G0.colwise().sum().transpose();
  if (sum.cwiseAbs().maxCoeff() > 1e-9 * C_ * static_cast<double>(std::max<Index>(G0.rows(), 1)))
    throw std::invalid_argument("svr warm start: initial Gamma does not sum to zero");
  for (Index i = 0; i < G0.rows(); ++i) {
    for (Index k = 0; k < d_; ++k) G_[at(i, k, d_)] = G0(i, k);
    double nrm = dual_norm(G(i), d_, pr_.loss_norm);
    if (nrm > C_ * (1 + 1e-9))
      throw std::invalid_argument("svr warm start: row " + std::to_string(i + 1) + " has ||Gamma||_q = " +
                                  std::to_string(nrm) + " > C");
    if (nrm > C_) {  // rounding only: put it back on the ball
      for (Index k = 0; k < d_; ++k) G_[at(i, k, d_)] *= C_ / nrm;
      nrm = C_;
    }
    norm_[static_cast<std::size_t>(i)] = nrm;
    inv_norm_[static_cast<std::size_t>(i)] = nrm > 0 ? 1.0 / nrm : 0.0;
  }
  for (Index j = 0; j < G0.rows(); ++j) {
    if (norm_[static_cast<std::size_t>(j)] == 0) continue;
    const float* Kj = cache_->row(j, active_, true);
    for (Index i = 0; i < l_; ++i)
      for (Index k = 0; k < d_; ++k) g_[at(i, k, d_)] += static_cast<double>(Kj[i]) * G(j)[k];
  }
}

// b from the optimality conditions: per output k, the average over free rows whose condition
// fixes b_k (up = dn), as LIBSVM does for d = 1; else the middle of the feasible interval.
Eigen::VectorXd Smo::bias() const {
  Eigen::VectorXd b(d_);
  std::vector<double> up(static_cast<std::size_t>(d_)), dn(up.size());
  std::vector<double> sum(up.size(), 0.0), lo(up.size(), -kInf), hi(up.size(), kInf);
  std::vector<Index> count(up.size(), 0);
  for (Index i = 0; i < l_; ++i) {
    axis_rates(i, up.data(), dn.data());
    const double nrm = norm_[static_cast<std::size_t>(i)];
    const bool free_sv = nrm > 0 && !at_bound(i);
    for (Index k = 0; k < d_; ++k) {
      lo[k] = std::max(lo[k], up[k]);
      hi[k] = std::min(hi[k], dn[k]);
      if (free_sv && std::abs(up[k] - dn[k]) <= 1e-9 * (1 + std::abs(up[k]))) {
        sum[k] += up[k];
        ++count[k];
      }
    }
  }
  for (Index k = 0; k < d_; ++k) {
    if (count[k] > 0) {
      b(k) = sum[k] / static_cast<double>(count[k]);
    } else if (std::isfinite(lo[k]) && std::isfinite(hi[k])) {
      b(k) = 0.5 * (lo[k] + hi[k]);
    } else {
      b(k) = std::isfinite(lo[k]) ? lo[k] : (std::isfinite(hi[k]) ? hi[k] : 0.0);
    }
  }
  return b;
}

double Smo::objective() const {
  // F = sum_i 1/2 G_i.(g_i + y_i) - y_i.G_i + eps ||G_i||_q = sum_i 1/2 G_i.(g_i - y_i) + eps ||G_i||_q
  double f = 0;
  for (Index i = 0; i < l_; ++i) {
    if (norm_[static_cast<std::size_t>(i)] == 0) continue;
    for (Index k = 0; k < d_; ++k) f += 0.5 * G(i)[k] * (g(i)[k] - y_[at(i, k, d_)]);
    f += eps_ * norm_[static_cast<std::size_t>(i)];
  }
  return f;
}

SmoResult Smo::run() {
  // p = infinity steers by the gap-minimising b from the start (tests/svr/ipopt_agreement_test,
  // d = 2, 3, seeds 24 .. 26: 1100 .. 12600 iterations, 0.03 .. 1.3 s; steered by bias() they
  // took 0.4 .. 0.8 s where it certified and one set crawled to the stall guard at a gap of
  // 50 x tol). p = 1 certifies as fast by bias() (0.03 .. 0.16 s against 0.08 .. 0.85 s), and
  // switches only where that stalls.
  if (pr_.loss_norm == LossNorm::infinity) steer_by_gap_minimum_ = true;
  warm_start();
  // p = 2, d > 1: steered by the bias from the first step. The coordinate directions see a row on
  // its ball as a half-line on every axis, while its optimality set is a ray: where many rows are
  // bounded the axis phase "converged" with a true gap of 1.3 at tol 1e-3 and left twice its own
  // work to the bias phase (l = 2000, 40 inputs: 3584 + 7204 iterations, against 7522 in all
  // when the bias steers from the start).
  if (d_ > 1 && pr_.loss_norm == LossNorm::two) bias_phase_ = true;
  const std::int64_t shrink_every = std::min<std::int64_t>(l_, 1000);
  std::int64_t counter = shrink_every;
  bool unshrunk_near_end = false;
  bool converged = false;
  double gap = kInf;
  while (iterations_ < opt_.max_iterations) {
    // No shrinking in the bias phase (p = 2): a row on its ball is settled only while its Gamma
    // is aligned with its residual, and the residuals keep turning. Set aside while near b and
    // deep on its ray, such rows had drifted to 35 x the gap when brought back (l = 4000, d = 2:
    // 23529 iterations instead of 17554, twice the time).
    if (opt_.shrinking && !bias_phase_ && --counter == 0) {
      counter = shrink_every;
      if (std::isfinite(gap)) shrink();
    }
    gap = select();
    if (opt_.shrinking && !unshrunk_near_end && gap <= 10 * opt_.tolerance) {
      // As LIBSVM: once close, bring every row back and rebuild its gradient, then go on.
      unshrunk_near_end = true;
      reconstruct_and_unshrink();
      gap = select();
    }
    if (gap < opt_.tolerance || i_ < 0) {
      if (!all_active()) {
        reconstruct_and_unshrink();
        counter = shrink_every;
        continue;
      }
      if (d_ > 1 && !bias_phase_) {
        bias_phase_ = true;
        bias_phase_from_ = iterations_;
        continue;
      }
      converged = gap < opt_.tolerance;
      if (!converged && bias_phase_ && pr_.loss_norm == LossNorm::two && finish_by_newton()) {
        best_bias_gap_at_ = iterations_;
        continue;
      }
      break;
    }
    if (bias_phase_) {
      // Stall guard: the bias phase has no convergence proof for every case (see smo.hpp); when
      // its best gap has not fallen by 0.1% for 20 l + 1000 steps it is crawling, and it stops
      // (converged = false, the gap reached reported) rather than run to max_iterations.
      if (gap < 0.999 * best_bias_gap_) {
        best_bias_gap_ = gap;
        best_bias_gap_at_ = iterations_;
      } else if (pr_.loss_norm != LossNorm::two && !steer_by_gap_minimum_ &&
                 iterations_ - best_bias_gap_at_ > l_ + 100) {
        // p = 1 steered by bias(): its stall is bias()'s, the gap-minimising b takes over.
        steer_by_gap_minimum_ = true;
        best_bias_gap_at_ = iterations_;
      } else if (pr_.loss_norm == LossNorm::two && iterations_ - best_bias_gap_at_ > finish_wait_ &&
                 iterations_ - finish_tried_at_ > finish_wait_) {
        // p = 2 crawling: Newton's finish for the structure reached, long before the stall guard
        // (l = 1000, linear kernel, d = 2: the guard's 20 l + 1000 steps were 70 % of the time).
        finish_tried_at_ = iterations_;
        if (finish_by_newton()) {
          best_bias_gap_at_ = iterations_;
          continue;
        }
      } else if (iterations_ - best_bias_gap_at_ > 20 * l_ + 1000) {
        if (pr_.loss_norm == LossNorm::two && finish_by_newton()) {
          best_bias_gap_at_ = iterations_;
          continue;
        }
        break;
      }
    }
    step();
    ++iterations_;
    if (!last_step_moved_) {
      // A pair that cannot improve: in the axis phase the axes have said all they can; in the
      // bias phase the next pair is tried, until kMaxRefusedPairs in a row have refused.
      if (d_ > 1 && !bias_phase_) {
        if (!all_active()) reconstruct_and_unshrink();
        bias_phase_ = true;
        bias_phase_from_ = iterations_;
        continue;
      }
      if (refused_.size() < kMaxRefusedPairs) {
        refused_.emplace_back(i_, j_);
        continue;
      }
      if (pr_.loss_norm == LossNorm::two && finish_by_newton()) {
        best_bias_gap_at_ = iterations_;
        continue;
      }
      if (pr_.loss_norm != LossNorm::two && !steer_by_gap_minimum_) {
        // p = 1 steered by bias(): every pair its b offers refuses (l = 1000, 40 inputs, d = 2:
        // at a gap of 0.37 after 1190 steps); the gap-minimising b takes over, as on a stall.
        steer_by_gap_minimum_ = true;
        refused_.clear();
        best_bias_gap_at_ = iterations_;
        continue;
      }
      break;
    }
    refused_.clear();
    if (opt_.progress && opt_.progress_every > 0 && iterations_ % opt_.progress_every == 0) {
      SmoProgress p{iterations_, gap, static_cast<Index>(active_.size()), support_vectors()};
      if (!opt_.progress(p)) break;
    }
  }
  if (!all_active()) reconstruct_and_unshrink();
  SmoResult r;
  r.gamma.resize(l_, d_);
  for (Index i = 0; i < l_; ++i)
    for (Index k = 0; k < d_; ++k) r.gamma(i, k) = G(i)[k];
  // The bias phase certified its gap with a b of its own: that b is the model's.
  r.bias = certified_bias_.empty() ? bias() : Eigen::Map<const Eigen::VectorXd>(certified_bias_.data(), d_);
  r.dual_objective = objective();
  r.gap = gap;
  r.iterations = iterations_;
  r.final_phase_iterations = bias_phase_ ? iterations_ - bias_phase_from_ : 0;
  r.newton_finishes = newton_finishes_;
  r.converged = converged;
  r.support_vectors = support_vectors();
  for (Index i = 0; i < l_; ++i) r.bounded_support_vectors += at_bound(i) ? 1 : 0;
  return r;
}

}  // namespace

SmoResult solve_smo(const DualProblem& problem, const SmoOptions& options) {
  problem.validate();
  if (!(options.tolerance > 0)) throw std::invalid_argument("svr: the tolerance must be > 0");
  Smo smo(problem, options);
  return smo.run();
}

}  // namespace rigdrive::svr
