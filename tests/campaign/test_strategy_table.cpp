// The one table of strategies: every name the campaign file accepts makes its own strategy, and
// a name outside it is refused, never made into some default.
#include "campaign/strategy_table.hpp"

#include "campaign_test_support.hpp"

#include "rigdrive/campaign/campaign_spec.hpp"
#include "rigdrive/signal/excitation.hpp"

#include <gtest/gtest.h>

#include <set>
#include <string>

using namespace rigdrive;

TEST(StrategyTable, EveryNameTheCampaignFileAcceptsMakesItsOwnStrategy) {
  // A 2x2 rig model that is the identity at lag 0: enough to make every strategy.
  const double fs = 204.8;
  const sysid::InverseFir hinv(0, {Eigen::MatrixXd::Identity(2, 2)}, fs);
  const std::optional<limits::ForwardModel> forward = limits::ForwardModel({Eigen::MatrixXd::Identity(2, 2)}, fs);
  const control::CompositeInverse composite(hinv);
  const control::TrainingSet d0(control::NonlinearOptions{});
  const limits::DriveSolveOptions solve;
  signal::ExcitationSpec s;
  s.channels = 2;
  s.duration_s = 4.0;
  s.unit = "m/s^2";
  const signal::TimeHistory desired = signal::generate_excitation(s);
  const Eigen::VectorXd weights;
  const campaign::StrategyInputs inputs{.linear = hinv, .frf = hinv, .composite = composite, .d0 = d0, .forward = forward,
                                        .forward_solve = solve, .desired = desired, .weights = weights, .log = {}};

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
