#pragma once
// Newton's finish of the sphere selection (p = 2, d > 1): where pair steps crawl, Newton's method
// on the optimality conditions of the structure the steps have reached (which rows are on their
// balls, free or zero: sphere_newton.hpp). The linear kernel with d = 2 needs it: two rows on
// their balls cannot turn together, so pair steps chase a row in and out of its ball. The system
// is dense in the bound rows' angles and the free rows' entries, so only for up to 1000 unknowns;
// beyond (the linear kernel, d = 2, l > 1000) a crawl runs into the stall guard, not converged.
// Private to the SMO solver.

#include "smo_state.hpp"

#include <Eigen/Core>

#include <cstdint>

namespace rigdrive::svr::detail {

class NewtonFinish {
 public:
  explicit NewtonFinish(Index l) : wait_(2 * l + 100) {}

  // Whether a crawl of `crawl` steps is due a finish: after 2 l + 100 steps of crawl, and as long
  // since the last try (long before the stall guard). Notes the try.
  bool due(std::int64_t crawl, std::int64_t iteration);
  // True when the state moved to the optimum of its structure, no worse than it was; b (in: the
  // start) is then that optimum's bias. False leaves the state as it was.
  bool finish(SmoState& state, Eigen::VectorXd& b, double tolerance);
  std::int64_t finishes() const { return finishes_; }

 private:
  std::int64_t wait_;
  std::int64_t tried_at_ = 0;
  std::int64_t attempts_ = 0;  // Newton run
  std::int64_t finishes_ = 0;  // ... and taken
};

}  // namespace rigdrive::svr::detail
