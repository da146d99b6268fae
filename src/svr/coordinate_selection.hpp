#pragma once
// LIBSVM's working-set selection (Fan, Chen and Lin 2005) on each output: the row with the largest
// rate up along some axis e_k, and its partner by the second-order gain (up_i - dn_j)^2 / eta_ij
// along the same axis. For d = 1 it is LIBSVM's rule and its gap LIBSVM's m(alpha) - M(alpha). For
// d > 1 (p = 1 and infinity only) it is the first phase: the axes see a row on its ball as a
// half-line where its optimality set is a face, so a final phase steered by the bias takes over.
// Private to the SMO solver.

#include "working_set.hpp"

#include <vector>

namespace rigdrive::svr::detail {

// The rates of the last selection pass (first_order.hpp), which shrinking judges the rows by.
struct AxisRates {
  std::vector<double> up, dn;       // per active row, row-major l x d
  std::vector<double> maxup, mindn;  // per output, over the active rows
};

class CoordinateSelection final : public WorkingSetSelection {
 public:
  explicit CoordinateSelection(SmoState& state);
  double select(WorkingPair& pair) override;
  const AxisRates& rates() const { return rates_; }

 private:
  AxisRates rates_;
  std::vector<Index> argmaxup_;
};

}  // namespace rigdrive::svr::detail
