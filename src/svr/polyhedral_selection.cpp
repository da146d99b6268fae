#include "polyhedral_selection.hpp"

#include "first_order.hpp"

namespace rigdrive::svr::detail {

PolyhedralSelection::PolyhedralSelection(SmoState& state, double tolerance, const RefusedPairs& refused)
    : BiasSteering(state, tolerance, refused),
      steering_(state.loss == LossNorm::infinity ? Steering::by_gap_minimum : Steering::by_averages) {}

double PolyhedralSelection::select(WorkingPair& pair) {
  const Index d = state_.d;
  Eigen::VectorXd b = per_output_bias(state_);
  if (steering_ == Steering::by_gap_minimum) {
    // Start from the better of the averages and the last b: one step moves the sets little.
    if (certified_bias_.size() == static_cast<std::size_t>(d)) {
      const Eigen::VectorXd last = Eigen::Map<const Eigen::VectorXd>(certified_bias_.data(), d);
      if (worst_distance(last) < worst_distance(b)) b = last;
    }
    b = gap_minimising_bias(b);
  }
  const double gap = select_from_bias(b, pair);
  if (pair.i >= 0 || gap < tolerance_) return gap;
  // No pair from b. If b came from the averages, whose gap can be twice the smallest, the b that
  // minimises the gap either certifies the state as it is or steers the pair search from a better
  // place; if none is found from there either, the pair whose sets lie farthest apart.
  const Eigen::VectorXd best = gap_minimising_bias(b);
  const double best_gap = select_from_bias(best, pair);
  if (pair.i < 0 && best_gap >= tolerance_) select_by_set_distance(best, pair);
  return best_gap;
}

Rescue PolyhedralSelection::on_crawl(std::int64_t crawl, std::int64_t /*iteration*/) {
  if (steering_ != Steering::by_averages || crawl <= state_.l + 100) return Rescue::none;
  return rescue();
}

// Every pair the averages offer refuses, or they crawl: the gap-minimising b takes over.
Rescue PolyhedralSelection::rescue() {
  if (steering_ == Steering::by_gap_minimum) return Rescue::none;
  steering_ = Steering::by_gap_minimum;
  return Rescue::steering;
}

}  // namespace rigdrive::svr::detail
