// The one table of strategies: every name the campaign file accepts makes its own strategy, and
// a name outside it is refused, never made into some default.
#include "campaign/strategy_table.hpp"

#include "campaign_test_support.hpp"

#include "rigdrive/campaign/campaign_spec.hpp"
#include "rigdrive/control/frequency_wls.hpp"
#include "rigdrive/signal/excitation.hpp"

#include <gtest/gtest.h>

#include <set>
#include <string>
#include <vector>

using namespace rigdrive;

namespace {

// A 2x2 rig model that is the identity at lag 0: enough to make every strategy.
struct IdentityModels {
  double fs = 204.8;
  sysid::InverseFir hinv{0, {Eigen::MatrixXd::Identity(2, 2)}, fs};
  std::optional<limits::ForwardModel> forward = limits::ForwardModel({Eigen::MatrixXd::Identity(2, 2)}, fs);
  control::CompositeInverse composite{hinv};
  control::TrainingSet d0{control::NonlinearOptions{}};
  limits::DriveSolveOptions solve;
  signal::TimeHistory desired = [] {
    signal::ExcitationSpec s;
    s.channels = 2;
    s.duration_s = 4.0;
    s.unit = "m/s^2";
    return signal::generate_excitation(s);
  }();
  Eigen::VectorXd weights;
  // Where stretch-newton's short plays would go: a rig that answers with its drive.
  struct EchoRig final : control::Rig {
    signal::TimeHistory play(const signal::TimeHistory& drive) override { return drive; }
    Eigen::Index drive_channels() const override { return 2; }
    Eigen::Index response_channels() const override { return 2; }
    double sample_rate() const override { return 204.8; }
    std::string describe() const override { return "echo"; }
  };
  mutable EchoRig short_rig;
  campaign::StrategyInputs inputs(signal::BandPass band = {.f_low_hz = 0.5, .f_high_hz = 50.0},
                                  control::FrequencyWlsOptions frequency_wls = {}) const {
    return {.linear = hinv, .frf = hinv, .composite = composite, .d0 = d0, .forward = forward, .forward_solve = solve,
            .desired = desired, .weights = weights, .log = {}, .band = band, .frequency_wls = frequency_wls,
            .short_rig = &short_rig};
  }
};

}  // namespace

TEST(StrategyTable, EveryNameTheCampaignFileAcceptsMakesItsOwnStrategy) {
  const IdentityModels m;
  const campaign::StrategyInputs inputs = m.inputs();

  ASSERT_EQ(campaign::strategy_keys().size(), campaign::strategy_table().size());
  std::set<std::string> names;
  for (const std::string& key : campaign::strategy_keys()) {
    const campaign::StrategyKind& kind = campaign::strategy_kind(key);
    EXPECT_EQ(kind.key, key);
    ASSERT_TRUE(kind.make) << key;
    const auto strategy = kind.make(inputs);
    ASSERT_NE(strategy, nullptr) << key;
    names.insert(strategy->name());
    // The reader takes it (with what it needs).
    std::string text = "[iteration]\nstrategies = [\"" + key + "\"]\n";
    EXPECT_EQ(campaign::testing::error_of(text), "") << key;
  }
  EXPECT_EQ(names.size(), campaign::strategy_keys().size()) << "two names made the same strategy";
}

TEST(StrategyTable, AnUnknownNameIsRefusedNamingTheKnownOnes) {
  try {
    campaign::strategy_kind("observe-adapt-sum");
    FAIL() << "an unknown strategy must be refused";
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("unknown strategy \"observe-adapt-sum\""), std::string::npos) << what;
    for (const std::string& key : campaign::strategy_keys()) EXPECT_NE(what.find(key), std::string::npos) << what;
  }
  EXPECT_NE(campaign::testing::error_of("[iteration]\nstrategies = [\"observe-adapt-sum\"]\n").find("unknown strategy"),
            std::string::npos);
}

// The table makes frequency-wls with the inputs' options, its band the campaign's correction band.
TEST(StrategyTable, FrequencyWlsTakesTheCampaignsOptions) {
  control::FrequencyWlsOptions o;
  o.lambda = 0.3;
  o.power = 1.5;
  o.adapt = false;
  o.trust_first = false;
  o.lambda_min = 0.02;
  o.lambda_max = 2.0;
  o.band_steps = {4.0, 9.0};
  const IdentityModels m;
  const campaign::StrategyInputs inputs = m.inputs({.f_low_hz = 1.0, .f_high_hz = 30.0}, o);
  const auto made = campaign::strategy_kind("frequency-wls").make(inputs);
  const auto* fwls = dynamic_cast<const control::FrequencyWls*>(made.get());
  ASSERT_NE(fwls, nullptr);
  const control::FrequencyWlsOptions& got = fwls->options();
  EXPECT_EQ(fwls->lambda(), 0.3);
  EXPECT_EQ(got.power, 1.5);
  EXPECT_FALSE(got.adapt);
  EXPECT_FALSE(got.trust_first);
  EXPECT_EQ(got.lambda_min, 0.02);
  EXPECT_EQ(got.lambda_max, 2.0);
  EXPECT_EQ(got.band_steps, (std::vector<double>{4.0, 9.0}));
  EXPECT_EQ(got.f_low_hz, 1.0);
  EXPECT_EQ(got.f_high_hz, 30.0);
}
