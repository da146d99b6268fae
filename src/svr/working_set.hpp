#pragma once
// Working-set selection of the SMO solver (smo.hpp): which pair of rows the next step moves, and
// the optimality gap it is chosen by. One rule per loss, as LIBSVM has one per formulation:
//   CoordinateSelection  LIBSVM's rule on each output (d = 1; the first phase of p = 1, infinity)
//   SphereSelection      d > 1, p = 2: every row's optimality set is a ball, a point or a ray
//   PolyhedralSelection  d > 1, p = 1 and infinity: the sets are faces and boxes
// Private to the solver.

#include "smo_state.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <utility>
#include <vector>

namespace rigdrive::svr::detail {

struct WorkingPair {
  Index i = -1, j = -1;  // i < 0: no pair violates
  double violation = 0;  // d > 1: the first-order violation the pair was chosen for
};

// Pairs whose step did not move since the last step that did (the solver keeps the list; the
// selections of the final phase pass them over).
using RefusedPairs = std::vector<std::pair<Index, Index>>;

// What a selection can try when its pair steps stop gaining.
enum class Rescue {
  none,      // nothing (left to try)
  failed,    // tried, the state is as it was
  steering,  // the pairs are steered differently from now on; the pair chosen still stands
  state,     // the state moved: select again
};

class WorkingSetSelection {
 public:
  virtual ~WorkingSetSelection() = default;
  WorkingSetSelection(const WorkingSetSelection&) = delete;
  WorkingSetSelection& operator=(const WorkingSetSelection&) = delete;

  // The optimality gap of the active rows; the pair to move goes to `pair` (i < 0: none).
  virtual double select(WorkingPair& pair) = 0;
  // g_t += (K_it - K_jt) delta on the active rows, after a step moved G_i by delta and G_j by
  // -delta. A selection may measure the rows as it goes (SphereSelection does).
  virtual void update_gradient(const float* Ki, const float* Kj, const double* delta);
  // The state changed other than by a step (rows brought back): measure it anew.
  virtual void remeasure() {}
  // The bias of the model: the one the last gap was measured from, where there is one.
  virtual Eigen::VectorXd bias() const;
  // The steps have crawled `crawl` iterations without a 0.1 % gain of the gap: Rescue::none when
  // it is too early to do anything about it.
  virtual Rescue on_crawl(std::int64_t /*crawl*/, std::int64_t /*iteration*/) { return Rescue::none; }
  // Every pair refuses, or the crawl went on far too long: the last thing to try.
  virtual Rescue rescue() { return Rescue::none; }
  virtual std::int64_t newton_finishes() const { return 0; }

 protected:
  explicit WorkingSetSelection(SmoState& state) : state_(state) {}
  SmoState& state_;
};

}  // namespace rigdrive::svr::detail
