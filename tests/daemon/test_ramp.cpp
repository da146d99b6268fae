// The ramp is a raised cosine: checked against the closed form, and its largest per-tick change
// against the bound pi d / (2 N) that drive_check relies on.
#include "rigdrive/daemon/ramp.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

using rigdrive::daemon::Ramp;

TEST(Ramp, RaisedCosineEndsExactlyAtTarget) {
  const double from[2] = {0.02, -0.01};
  const double to[2] = {0.0, 0.0};
  Ramp r;
  r.start(from, to, 2, 50);
  double out[2];
  double prev0 = from[0];
  double max_step = 0.0;
  for (int k = 1; k <= 50; ++k) {
    const bool last = r.next(out);
    EXPECT_EQ(last, k == 50);
    const double expect0 = 0.02 + (0.0 - 0.02) * 0.5 * (1.0 - std::cos(std::numbers::pi * k / 50.0));
    EXPECT_NEAR(out[0], expect0, 1e-15);
    max_step = std::max(max_step, std::fabs(out[0] - prev0));
    prev0 = out[0];
  }
  EXPECT_EQ(out[0], 0.0);
  EXPECT_EQ(out[1], 0.0);
  // Never a step: the largest change per tick is the raised cosine's peak slope, pi d / (2 N).
  EXPECT_LE(max_step, std::numbers::pi * 0.02 / (2.0 * 50.0) + 1e-15);
  EXPECT_GT(max_step, 0.99 * std::numbers::pi * 0.02 / (2.0 * 50.0));
  // Past the end it stays at the target.
  EXPECT_TRUE(r.next(out));
  EXPECT_EQ(out[0], 0.0);
}

TEST(Ramp, OneTickRampJumpsToTarget) {
  const double from[1] = {1.0};
  const double to[1] = {2.0};
  Ramp r;
  r.start(from, to, 1, 0);  // clamped to 1 tick
  double out[1];
  EXPECT_TRUE(r.next(out));
  EXPECT_EQ(out[0], 2.0);
}
