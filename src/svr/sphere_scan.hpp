#pragma once
// The measurements the sphere selection (p = 2) steers by: each row's distance from b to its
// optimality set, the farthest row, and the mean of the free rows' points (the next b), taken
// while a step updates the gradient: one pass over the rows per step instead of three. That pass
// is the solver's inner loop for d > 1 (docs/performance.md), so for d = 2, 3, 4 it runs with d
// fixed at compile time, without divisions or branches. Private to the SMO solver.

#include "smo_state.hpp"

#include <vector>

namespace rigdrive::svr::detail {

struct SphereScan {
  std::vector<double> b;     // the b the distances are measured from
  std::vector<double> dist;  // per row, dist(b, S_i) of the last pass
  std::vector<double> next;  // the sum of the free rows' points, for the next b
  double next_count = 0;
  bool b_is_free_mean = true;  // false: no free row, b is the last one (or where rays meet)
  double worst2 = 0;           // the largest dist^2 and its row
  Index row = -1;
  bool valid = false;  // false: the next selection measures every row from scratch

  // A full pass over the active rows from b.
  void measure(const SmoState& state);
  // The step's gradient update fused with the pass: the state after the step is measured from
  // the mean of the free points before it (any b certifies; the lag only steers a little staler).
  void update_and_measure(SmoState& state, const float* Ki, const float* Kj, const double* delta);
};

}  // namespace rigdrive::svr::detail
