#pragma once
// LIBSVM's shrinking for the coordinate phase: every min(l, 1000) selections the rows at a bound
// that cannot take part in any violating pair are set aside, and once the gap first comes within
// 10 x the tolerance every row is brought back (its gradient rebuilt) and re-checked. The final
// phase of d > 1 does not shrink: a row on its ball is settled only while its Gamma is aligned
// with its residual, and the residuals keep turning. Private to the SMO solver.

#include "coordinate_selection.hpp"
#include "smo_state.hpp"

#include <algorithm>
#include <cstdint>

namespace rigdrive::svr::detail {

class Shrinking {
 public:
  Shrinking(bool on, Index l) : on_(on), every_(std::min<std::int64_t>(l, 1000)), countdown_(every_) {}

  // Called before each selection of the coordinate phase: true once every min(l, 1000) calls.
  bool due() {
    if (!on_ || --countdown_ != 0) return false;
    countdown_ = every_;
    return true;
  }
  // The rows were brought back: count a full period again.
  void restart() { countdown_ = every_; }
  // True the first time the gap is within 10 x the tolerance (shrinking on): bring every row back.
  bool unshrink_near_end(double gap, double tolerance) {
    if (!on_ || unshrunk_ || !(gap <= 10 * tolerance)) return false;
    unshrunk_ = true;
    return true;
  }

 private:
  bool on_;
  std::int64_t every_, countdown_;
  bool unshrunk_ = false;
};

// Sets aside the active rows at a bound (G_i = 0 or on the ball) that cannot take part in any
// violating pair against the extremes of the last selection pass (`rates`, LIBSVM's rule).
void shrink(SmoState& state, const AxisRates& rates);

}  // namespace rigdrive::svr::detail
