// The strategies that step through the forward model H, named in a campaign file: the campaign
// identifies H for them, each starts from linear iteration's first drive, and its steps bring the
// error down on the nonlinear trailer.

#include "campaign_test_support.hpp"

#include <gtest/gtest.h>

#include <string>

using namespace rigdrive;
using namespace rigdrive::campaign::testing;

namespace {

struct ForwardStrategy {
  std::string key;
  std::string log_line;  // a line only this strategy writes to the progress log
};

class CampaignForwardStrategy : public ::testing::TestWithParam<ForwardStrategy> {};

TEST_P(CampaignForwardStrategy, StartsWhereLinearDoesAndImproves) {
  const ForwardStrategy& s = GetParam();
  const auto dir = fresh_dir(s.key);
  const FinishedCampaign c =
      run_campaign_in(dir, small_campaign("[target.road]\nduration_s = 6.0\n", "[\"linear\", \"" + s.key + "\"]", 3));
  ASSERT_EQ(c.outcome.strategies.size(), 2u) << c.log;
  const control::IterationResult& linear = c.outcome.strategies[0].result;
  const control::IterationResult& forward = c.outcome.strategies[1].result;
  EXPECT_EQ(forward.strategy, s.key);
  ASSERT_GE(forward.steps.size(), 2u) << c.log;
  // The same first drive (Hinv applied to the target), so the same first play.
  EXPECT_EQ(forward.steps[0].error_ratio, linear.steps[0].error_ratio) << c.log;
  const double first = forward.steps[0].error_ratio.maxCoeff();
  const double best = forward.best_step().error_ratio.maxCoeff();
  EXPECT_LT(best, 0.8 * first) << c.log;
  EXPECT_NE(c.log.find(s.log_line), std::string::npos) << c.log;
}

INSTANTIATE_TEST_SUITE_P(Named, CampaignForwardStrategy,
                         ::testing::Values(ForwardStrategy{"gauss-newton-secant", "gauss-newton-secant"},
                                           ForwardStrategy{"frequency-wls", "frequency-wls: actual / promised decrease"}),
                         [](const ::testing::TestParamInfo<ForwardStrategy>& p) {
                           std::string name;
                           for (char ch : p.param.key) name += ch == '-' ? '_' : ch;
                           return name;
                         });

}  // namespace
