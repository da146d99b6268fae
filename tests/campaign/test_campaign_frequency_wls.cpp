// Strategy "frequency-wls"'s [frequency_wls] table: read strictly, and a start lambda other than
// the default changing the plays after the first (that the table carries each key into the
// strategy: test_strategy_table.cpp).

#include "campaign_test_support.hpp"

#include "rigdrive/campaign/campaign_spec.hpp"
#include "rigdrive/control/frequency_wls.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <iterator>
#include <string>
#include <vector>

using namespace rigdrive;
using namespace rigdrive::campaign::testing;

TEST(CampaignSpecFrequencyWls, EveryKeyIsReadAndDefaultsAreTheStrategysOwn) {
  const control::FrequencyWlsOptions own;
  const auto plain = campaign::parse_campaign_spec("", "c.toml", "/tmp");
  EXPECT_EQ(plain.frequency_wls.lambda, own.lambda);
  EXPECT_EQ(plain.frequency_wls.power, own.power);
  EXPECT_EQ(plain.frequency_wls.adapt, own.adapt);
  EXPECT_EQ(plain.frequency_wls.trust_first, own.trust_first);
  EXPECT_EQ(plain.frequency_wls.lambda_min, own.lambda_min);
  EXPECT_EQ(plain.frequency_wls.lambda_max, own.lambda_max);
  EXPECT_TRUE(plain.frequency_wls.band_steps.empty());

  const auto spec = campaign::parse_campaign_spec(
      "[iteration]\nstrategies = [\"linear\", \"frequency-wls\"]\nband_high_hz = 40.0\n"
      "[frequency_wls]\nlambda = 0.3\npower = 0\nadapt = false\ntrust_first = false\nlambda_min = 0.01\n"
      "lambda_max = 3\nband_steps_hz = [5, 12.5]\n",
      "c.toml", "/tmp");
  EXPECT_EQ(spec.frequency_wls.lambda, 0.3);
  EXPECT_EQ(spec.frequency_wls.power, 0.0);
  EXPECT_FALSE(spec.frequency_wls.adapt);
  EXPECT_FALSE(spec.frequency_wls.trust_first);
  EXPECT_EQ(spec.frequency_wls.lambda_min, 0.01);
  EXPECT_EQ(spec.frequency_wls.lambda_max, 3.0);
  EXPECT_EQ(spec.frequency_wls.band_steps, (std::vector<double>{5.0, 12.5}));

  // As [forward] and [nonlinear]: read and checked whether or not its strategy is listed.
  EXPECT_EQ(error_of("[frequency_wls]\nlambda = 0.3\n"), "");
  expect_refused("[frequency_wls]\nlambda = 0\n", "2: key 'frequency_wls.lambda'");
}

TEST(CampaignSpecFrequencyWls, EachBadValueIsRefusedNamingFileLineAndKey) {
  const std::string t = "[frequency_wls]\n";
  expect_refused(t + "lamda = 0.3\n", "2: key 'frequency_wls.lamda'", "unknown key");
  expect_refused(t + "lambda = 0\n", "2: key 'frequency_wls.lambda'", "must be > 0");
  expect_refused(t + "lambda = -0.5\n", "2: key 'frequency_wls.lambda'", "must be > 0");
  expect_refused(t + "lambda = inf\n", "2: key 'frequency_wls.lambda'", "must be finite");
  expect_refused(t + "lambda = \"small\"\n", "2: key 'frequency_wls.lambda'", "must be a number");
  expect_refused(t + "power = -1\n", "2: key 'frequency_wls.power'", "must be >= 0");
  expect_refused(t + "adapt = 1\n", "2: key 'frequency_wls.adapt'");
  expect_refused(t + "trust_first = \"yes\"\n", "2: key 'frequency_wls.trust_first'");
  expect_refused(t + "lambda_min = 0\n", "2: key 'frequency_wls.lambda_min'", "must be > 0");
  expect_refused(t + "lambda_max = nan\n", "2: key 'frequency_wls.lambda_max'");
  expect_refused(t + "lambda = 0.5\nlambda_min = 0.1\nlambda_max = 0.05\n", "4: key 'frequency_wls.lambda_max'",
                 "must be >= lambda_min (0.1)");
  // lambda outside its bounds: named where the file gives it, else at the bound that excludes the default.
  expect_refused(t + "lambda = 20\n", "2: key 'frequency_wls.lambda'", "within [lambda_min, lambda_max] = [0.001, 10]");
  expect_refused(t + "lambda = 1e-4\n", "2: key 'frequency_wls.lambda'", "within [lambda_min, lambda_max]");
  expect_refused(t + "\nlambda_min = 2\n", "3: key 'frequency_wls.lambda_min'", "lambda (1, the default) must be within");
  expect_refused(t + "lambda_max = 0.5\n", "2: key 'frequency_wls.lambda_max'", "lambda (1, the default) must be within");
  // Band steps rise and lie inside [iteration]'s band (0.5..50 Hz unless given).
  expect_refused(t + "band_steps_hz = [10, 5]\n", "2: key 'frequency_wls.band_steps_hz'", "must rise: 5 after 10");
  expect_refused(t + "band_steps_hz = [5, 5]\n", "2: key 'frequency_wls.band_steps_hz'", "must rise");
  expect_refused(t + "band_steps_hz = [0.3]\n", "2: key 'frequency_wls.band_steps_hz'", "inside iteration's band (0.5, 50) Hz, not 0.3");
  expect_refused(t + "band_steps_hz = [5, 50]\n", "2: key 'frequency_wls.band_steps_hz'", "not 50");
  expect_refused("[iteration]\nband_high_hz = 20.0\n" + t + "band_steps_hz = [25]\n", "4: key 'frequency_wls.band_steps_hz'",
                 "(0.5, 20) Hz");
  expect_refused(t + "band_steps_hz = 5\n", "2: key 'frequency_wls.band_steps_hz'", "must be an array of numbers");
  EXPECT_EQ(error_of("[iteration]\nband_high_hz = 20.0\n" + t + "band_steps_hz = [4, 12]\n"), "");
}

// The documented example campaign reads and names every key of the table.
TEST(CampaignSpecFrequencyWls, TheExampleCampaignFileDocumentsTheKeys) {
  std::ifstream in(std::string(RIGDRIVE_SOURCE_DIR) + "/config/campaign-trailer.toml");
  const std::string text{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  ASSERT_FALSE(text.empty());
  EXPECT_NO_THROW(campaign::parse_campaign_spec(text, "campaign-trailer.toml", "/tmp"));
  EXPECT_NE(text.find("\n[frequency_wls]"), std::string::npos);
  for (const char* key : {"lambda", "power", "adapt", "trust_first", "lambda_min", "lambda_max", "band_steps_hz"}) {
    EXPECT_NE(text.find(std::string("\n# ") + key + " = "), std::string::npos) << key;
  }
}

// Through the whole campaign: the same first play (linear iteration's first drive), the start
// lambda in the strategy's first trust-test line, and a different second play than the default's.
TEST(CampaignFrequencyWls, TheStartLambdaReachesTheStrategy) {
  const std::string target = "[target.road]\nduration_s = 6.0\n";
  const std::string strategies = "[\"frequency-wls\"]";
  const FinishedCampaign plain = run_campaign_in(fresh_dir("fwls-default"), small_campaign(target, strategies, 2));
  const FinishedCampaign low =
      run_campaign_in(fresh_dir("fwls-lambda"), small_campaign(target, strategies, 2) + "[frequency_wls]\nlambda = 0.05\n");
  ASSERT_EQ(plain.outcome.strategies.size(), 1u) << plain.log;
  ASSERT_EQ(low.outcome.strategies.size(), 1u) << low.log;
  const control::IterationResult& a = plain.outcome.strategies[0].result;
  const control::IterationResult& b = low.outcome.strategies[0].result;
  ASSERT_GE(a.steps.size(), 2u) << plain.log;
  ASSERT_GE(b.steps.size(), 2u) << low.log;
  EXPECT_EQ(a.steps[0].error_ratio, b.steps[0].error_ratio);
  EXPECT_NE(plain.log.find("frequency-wls: actual / promised decrease"), std::string::npos) << plain.log;
  EXPECT_NE(plain.log.find("lambda 1 -> "), std::string::npos) << plain.log;
  EXPECT_NE(low.log.find("lambda 0.05 -> "), std::string::npos) << low.log;
  EXPECT_EQ(low.log.find("lambda 1 -> "), std::string::npos) << low.log;
  EXPECT_GT((a.steps[1].error_ratio - b.steps[1].error_ratio).cwiseAbs().maxCoeff(), 1e-6) << plain.log << low.log;
}
