#include "rigdrive/svr/smo.hpp"

#include "coordinate_selection.hpp"
#include "polyhedral_selection.hpp"
#include "shrinking.hpp"
#include "smo_state.hpp"
#include "smo_step.hpp"
#include "sphere_selection.hpp"

#include <cmath>
#include <memory>
#include <stdexcept>

namespace rigdrive::svr {
namespace {

using namespace detail;

// Pairs tried in vain, one after the other, before the final phase gives up (or is rescued).
constexpr std::size_t kMaxRefusedPairs = 64;

enum class Phase {
  coordinate,  // LIBSVM's rule on each output: d = 1 throughout, the start of p = 1 and infinity
  bias,        // d > 1, to the end: pairs steered by a bias estimate (bias_steering.hpp)
};

// The final phase has no convergence proof for every case (p = 1 and infinity; p = 2 beyond the
// reach of Newton's finish): when its best gap has not fallen by 0.1 % for 20 l + 1000 steps it
// is crawling, and it stops (not converged, the gap reached reported) rather than run on to
// max_iterations.
class StallGuard {
 public:
  explicit StallGuard(Index l) : limit_(20 * l + 1000) {}
  // True when `gap` is the best so far by 0.1 %.
  bool improved(double gap, std::int64_t iteration) {
    if (!(gap < 0.999 * best_)) return false;
    best_ = gap;
    best_at_ = iteration;
    return true;
  }
  std::int64_t crawl(std::int64_t iteration) const { return iteration - best_at_; }
  bool exhausted(std::int64_t iteration) const { return crawl(iteration) > limit_; }
  // The state or the steering changed: the crawl counts from here.
  void restart(std::int64_t iteration) { best_at_ = iteration; }
  // Rows brought back may violate more than the best gap seen: count anew.
  void reset(std::int64_t iteration) {
    best_ = kInf;
    best_at_ = iteration;
  }

 private:
  std::int64_t limit_;
  double best_ = kInf;
  std::int64_t best_at_ = 0;
};

class Smo {
 public:
  Smo(const DualProblem& problem, const SmoOptions& options)
      : options_(options), state_(problem, options.cache_mb), coordinate_(state_),
        shrinking_(options.shrinking, state_.l), stall_(state_.l) {
    if (state_.d > 1 && state_.loss == LossNorm::two) {
      final_ = std::make_unique<SphereSelection>(state_, options.tolerance, refused_);
    } else if (state_.d > 1) {
      final_ = std::make_unique<PolyhedralSelection>(state_, options.tolerance, refused_);
    }
  }

  SmoResult run();

 private:
  enum class Next { step, select_again, stop };
  Next at_rest(double gap, bool& converged);
  Next guard_stall(double gap);
  Next on_refused();
  Next report_progress(double gap) const;
  void enter_final_phase() {
    phase_ = Phase::bias;
    final_phase_from_ = iterations_;
  }
  void unshrink();
  // A rescue moved the state: the pairs refused before may move now, and the crawl counts anew.
  void rescued() {
    refused_.clear();
    stall_.restart(iterations_);
  }
  WorkingSetSelection& selection() { return phase_ == Phase::coordinate ? coordinate_ : *final_; }
  SmoResult result(double gap, bool converged) const;

  const SmoOptions& options_;
  SmoState state_;
  RefusedPairs refused_;  // pairs whose step did not move since the last step that did
  CoordinateSelection coordinate_;
  std::unique_ptr<WorkingSetSelection> final_;  // d > 1: SphereSelection or PolyhedralSelection
  Phase phase_ = Phase::coordinate;
  Shrinking shrinking_;
  StallGuard stall_;
  WorkingPair pair_;
  std::int64_t iterations_ = 0;
  std::int64_t final_phase_from_ = 0;
};

// LIBSVM's Solver::Solve, with phases: select, stop or move on when nothing violates, step.
SmoResult Smo::run() {
  state_.start_from(options_.initial_gamma);
  // p = 2, d > 1 is steered by the bias from the first step (sphere_selection.hpp).
  if (final_ && state_.loss == LossNorm::two) phase_ = Phase::bias;
  bool converged = false;
  double gap = kInf;
  while (iterations_ < options_.max_iterations) {
    if (phase_ == Phase::coordinate && shrinking_.due() && std::isfinite(gap)) shrink(state_, coordinate_.rates());
    gap = selection().select(pair_);
    if (shrinking_.unshrink_near_end(gap, options_.tolerance)) {
      unshrink();
      gap = selection().select(pair_);
    }
    Next next = Next::step;
    if (gap < options_.tolerance || pair_.i < 0) {
      next = at_rest(gap, converged);
    } else if (phase_ == Phase::bias) {
      next = guard_stall(gap);
    }
    if (next == Next::stop) break;
    if (next == Next::select_again) continue;
    const bool progress = take_step(state_, pair_, phase_ == Phase::bias, selection());
    ++iterations_;
    if (!progress) {
      if (on_refused() == Next::stop) break;
      continue;
    }
    refused_.clear();
    if (report_progress(gap) == Next::stop) break;
  }
  if (!state_.all_active()) unshrink();
  return result(gap, converged);
}

// Nothing violates by the tolerance, or no pair can descend: re-check the rows set aside, move on
// to the final phase, or stop (after a last rescue if the gap is not reached).
Smo::Next Smo::at_rest(double gap, bool& converged) {
  if (!state_.all_active()) {
    unshrink();
    shrinking_.restart();
    return Next::select_again;
  }
  if (phase_ == Phase::coordinate && final_) {
    enter_final_phase();
    return Next::select_again;
  }
  converged = gap < options_.tolerance;
  if (!converged && phase_ == Phase::bias && final_->rescue() == Rescue::state) {
    rescued();
    return Next::select_again;
  }
  return Next::stop;
}

Smo::Next Smo::guard_stall(double gap) {
  if (stall_.improved(gap, iterations_)) return Next::step;
  switch (final_->on_crawl(stall_.crawl(iterations_), iterations_)) {
    case Rescue::state:
      rescued();
      return Next::select_again;
    case Rescue::steering:
      stall_.restart(iterations_);
      return Next::step;
    case Rescue::failed:
      return Next::step;
    case Rescue::none:
      break;
  }
  if (!stall_.exhausted(iterations_)) return Next::step;
  if (final_->rescue() != Rescue::state) return Next::stop;
  rescued();
  return Next::select_again;
}

// The step did not move (or only by rounding). In the coordinate phase of d > 1 the axes have
// said all they can; otherwise the next pair is tried, until kMaxRefusedPairs in a row refused
// and nothing rescues them.
Smo::Next Smo::on_refused() {
  if (phase_ == Phase::coordinate && final_) {
    if (!state_.all_active()) unshrink();
    enter_final_phase();
    return Next::select_again;
  }
  if (refused_.size() < kMaxRefusedPairs) {
    refused_.emplace_back(pair_.i, pair_.j);
    return Next::select_again;
  }
  const Rescue r = phase_ == Phase::bias ? final_->rescue() : Rescue::none;
  if (r != Rescue::state && r != Rescue::steering) return Next::stop;
  rescued();
  return Next::select_again;
}

Smo::Next Smo::report_progress(double gap) const {
  if (!options_.progress || options_.progress_every <= 0 || iterations_ % options_.progress_every != 0)
    return Next::step;
  const SmoProgress p{iterations_, gap, static_cast<Index>(state_.active.size()), state_.support_vectors()};
  return options_.progress(p) ? Next::step : Next::stop;
}

void Smo::unshrink() {
  if (final_) final_->remeasure();
  stall_.reset(iterations_);
  state_.unshrink();
}

SmoResult Smo::result(double gap, bool converged) const {
  SmoResult r;
  r.gamma.resize(state_.l, state_.d);
  for (Index i = 0; i < state_.l; ++i)
    for (Index k = 0; k < state_.d; ++k) r.gamma(i, k) = state_.G(i)[k];
  // The final phase certified its gap with a b of its own: that b is the model's.
  r.bias = final_ ? final_->bias() : coordinate_.bias();
  r.dual_objective = state_.objective();
  r.gap = gap;
  r.iterations = iterations_;
  r.final_phase_iterations = phase_ == Phase::bias ? iterations_ - final_phase_from_ : 0;
  r.newton_finishes = final_ ? final_->newton_finishes() : 0;
  r.converged = converged;
  r.support_vectors = state_.support_vectors();
  r.kernel_rows = state_.cache->misses();
  for (Index i = 0; i < state_.l; ++i) r.bounded_support_vectors += state_.at_bound(i) ? 1 : 0;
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
