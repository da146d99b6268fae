// The Gauss-Newton strategy through the forward model, named in a campaign file: the campaign
// identifies H for it, it starts from linear iteration's first drive, and its steps through H
// and the plays' secants bring the error down on the nonlinear trailer.

#include "campaign_test_support.hpp"

#include <gtest/gtest.h>

using namespace rigdrive;
using namespace rigdrive::campaign::testing;

TEST(CampaignGaussNewton, ANamedCampaignStrategyStartsWhereLinearDoesAndImproves) {
  const auto dir = fresh_dir("gauss-newton");
  const FinishedCampaign c =
      run_campaign_in(dir, small_campaign("[target.road]\nduration_s = 6.0\n", R"(["linear", "gauss-newton-secant"])", 3));
  ASSERT_EQ(c.outcome.strategies.size(), 2u) << c.log;
  const control::IterationResult& linear = c.outcome.strategies[0].result;
  const control::IterationResult& gn = c.outcome.strategies[1].result;
  EXPECT_EQ(gn.strategy, "gauss-newton-secant");
  ASSERT_GE(gn.steps.size(), 2u) << c.log;
  // The same first drive (Hinv applied to the target), so the same first play.
  EXPECT_EQ(gn.steps[0].error_ratio, linear.steps[0].error_ratio) << c.log;
  const double first = gn.steps[0].error_ratio.maxCoeff();
  const double best = gn.best_step().error_ratio.maxCoeff();
  EXPECT_LT(best, 0.8 * first) << c.log;
  EXPECT_NE(c.log.find("gauss-newton-secant"), std::string::npos);
}
