#pragma once
// The final phase of the SMO solver for d > 1: pairs steered by a bias estimate b. Row i is
// optimal for b exactly when b lies in its optimality set S_i (bias_set.hpp), so the optimality
// gap from b is 2 max_i dist(b, S_i), zero exactly at an optimum (for d = 1 LIBSVM's gap). The row
// farthest from b moves along its steepest direction pi_i - b (pi_i the projection of b on S_i),
// its partner chosen by the second-order rule along it. What the sphere (p = 2) and the polyhedral
// (p = 1, infinity) selections share; private to the solver.

#include "working_set.hpp"

#include <Eigen/Core>

#include <vector>

namespace rigdrive::svr::detail {

// A partner must offer this fraction of the tolerance as first-order violation (a smaller one
// gives steps lost in rounding). For p = 2 the worst row always has a partner offering its full
// distance (b is a mean of the free rows' points); the polyhedral sets give no such bound, and a
// smaller fraction did not let them certify, only made the runs longer.
inline constexpr double kPartnerFraction = 0.5;

class BiasSteering : public WorkingSetSelection {
 public:
  // The b the last gap was measured from (per_output_bias before there is one).
  Eigen::VectorXd bias() const override;

 protected:
  BiasSteering(SmoState& state, double tolerance, const RefusedPairs& refused)
      : WorkingSetSelection(state), tolerance_(tolerance), refused_(refused) {}

  // The worst row by its distance from b, its partner by the second-order rule along the worst
  // row's steepest direction (the next worst where none can take it); b becomes the certified one.
  double select_from_bias(const Eigen::VectorXd& b, WorkingPair& pair);
  // Where no row far from b has a partner along its own steepest direction: the pair whose sets
  // lie farthest apart (alternating projections between them).
  void select_by_set_distance(const Eigen::VectorXd& b, WorkingPair& pair);
  // The b that minimises max_i dist(b, S_i) (gap_bias.hpp), searched from `start`.
  Eigen::VectorXd gap_minimising_bias(const Eigen::VectorXd& start) const;
  double worst_distance(const Eigen::VectorXd& b) const;
  // Makes direction_ a feasible unit direction for row i on its ball; false when nothing is left.
  virtual bool make_tangent(Index i);
  bool refused(Index i, Index j) const;

  const double tolerance_;
  const RefusedPairs& refused_;
  std::vector<double> direction_;       // the worst row's steepest direction
  std::vector<double> certified_bias_;  // the b of the last gap
};

}  // namespace rigdrive::svr::detail
