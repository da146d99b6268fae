// The per-frequency least-squares strategy named in a campaign file: the campaign identifies H
// for it, it starts from linear iteration's first drive, and its steps through H bring the error
// down on the nonlinear trailer.

#include "campaign_test_support.hpp"

#include <gtest/gtest.h>

using namespace rigdrive;
using namespace rigdrive::campaign::testing;

TEST(CampaignFrequencyWls, ANamedCampaignStrategyStartsWhereLinearDoesAndImproves) {
  const auto dir = fresh_dir("frequency-wls");
  const FinishedCampaign c =
      run_campaign_in(dir, small_campaign("[target.road]\nduration_s = 6.0\n", R"(["linear", "frequency-wls"])", 3));
  ASSERT_EQ(c.outcome.strategies.size(), 2u) << c.log;
  const control::IterationResult& linear = c.outcome.strategies[0].result;
  const control::IterationResult& fw = c.outcome.strategies[1].result;
  EXPECT_EQ(fw.strategy, "frequency-wls");
  ASSERT_GE(fw.steps.size(), 2u) << c.log;
  // The same first drive (Hinv applied to the target), so the same first play.
  EXPECT_EQ(fw.steps[0].error_ratio, linear.steps[0].error_ratio) << c.log;
  const double first = fw.steps[0].error_ratio.maxCoeff();
  const double best = fw.best_step().error_ratio.maxCoeff();
  EXPECT_LT(best, 0.8 * first) << c.log;
  // Its trust test reported in the progress log, under its own name.
  EXPECT_NE(c.log.find("frequency-wls: actual / promised decrease"), std::string::npos) << c.log;
}
