// Strategy "predict-correct-forward" in a campaign: its [forward] table read strictly, the forward
// model identified from the campaign's noise play and kept as forward.mat, and the strategy
// converging beside plain predict-correct on the offline trailer.

#include "campaign_test_support.hpp"

#include "rigdrive/campaign/campaign.hpp"
#include "rigdrive/limits/forward_model_file.hpp"
#include "rigdrive/io/atomic_file.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <sstream>

using namespace rigdrive;
using namespace rigdrive::campaign::testing;
namespace fs = std::filesystem;

TEST(CampaignSpecForward, TheForwardTableIsReadStrictly) {
  const auto spec = campaign::parse_campaign_spec(
      "[forward]\ntaps = 80\ngamma = 0.01\nlambda = 1e-3\ndifference_order = 2\n"
      "[iteration]\nstrategies = [\"linear\", \"predict-correct-forward\"]\n",
      "c.toml", "/tmp");
  ASSERT_TRUE(spec.forward.taps.has_value());
  EXPECT_EQ(*spec.forward.taps, 80);
  ASSERT_TRUE(spec.forward.gamma.has_value());
  EXPECT_EQ(*spec.forward.gamma, 0.01);
  EXPECT_EQ(spec.forward.lambda, 1e-3);
  EXPECT_EQ(spec.forward.difference_order, 2);
  const auto defaults = campaign::parse_campaign_spec("", "c.toml", "/tmp");
  EXPECT_FALSE(defaults.forward.taps.has_value());
  EXPECT_FALSE(defaults.forward.gamma.has_value());
  EXPECT_TRUE(campaign::parse_campaign_spec("[forward]\ngamma = \"auto\"\n", "c.toml", "/tmp").forward.auto_gamma);

  EXPECT_EQ(error_of("[forward]\ntap = 80\n").rfind("c.toml:2: key 'forward.tap': unknown key", 0), 0u) << error_of("[forward]\ntap = 80\n");
  EXPECT_NE(error_of("[forward]\ndifference_order = 3\n").find("c.toml:2: key 'forward.difference_order'"), std::string::npos)
      << error_of("[forward]\ndifference_order = 3\n");
  EXPECT_NE(error_of("[forward]\nlambda = -1\n").find("key 'forward.lambda'"), std::string::npos);
  EXPECT_NE(error_of("[forward]\ntaps = -5\n").find("key 'forward.taps'"), std::string::npos);
  EXPECT_NE(error_of("[forward]\ngamma = \"big\"\n").find("c.toml:2: key 'forward.gamma': must be a number >= 0 or \"auto\""),
            std::string::npos)
      << error_of("[forward]\ngamma = \"big\"\n");
  // The forward correction needs no psi: it runs on the linear part alone when psi is off.
  EXPECT_EQ(error_of("[nonlinear]\nenabled = false\n[iteration]\nstrategies = [\"predict-correct-forward\"]\n"), "");
  EXPECT_NE(error_of("[nonlinear]\nenabled = false\n[iteration]\nstrategies = [\"predict-correct\"]\n").find("enabled = true"),
            std::string::npos);
}

TEST(CampaignForward, BothPredictCorrectStrategiesRunAndTheForwardOneConverges) {
  const auto run = run_campaign_in(
      fresh_dir("forward"),
      small_campaign("[target.road]\nduration_s = 6.0\n", R"(["predict-correct", "predict-correct-forward"])", 3) +
          "[forward]\ntaps = 60\n");
  std::printf("%s", run.log.c_str());
  ASSERT_EQ(run.outcome.strategies.size(), 2u);
  const auto& inverse = run.outcome.strategies[0].result;
  const auto& forward = run.outcome.strategies[1].result;
  EXPECT_EQ(forward.strategy, "predict-correct-forward");
  // m_i falls: the best drive is a corrected one, well below the first drive's error.
  ASSERT_GE(forward.steps.size(), 2u);
  EXPECT_GT(forward.best_step().iteration, 0);
  EXPECT_LT(forward.best_step().max_error_ratio(), 0.7 * forward.steps.front().max_error_ratio());
  // Both start from the same composite first drive; they differ only in the correction.
  EXPECT_EQ(forward.steps.front().drive.data(), inverse.steps.front().drive.data());

  // H is kept, with the taps the [forward] table asked for, and reads back as a forward model.
  const auto file = limits::read_forward_model_file((run.spec.directory / "forward.mat").string());
  EXPECT_EQ(file.model.max_lag(), 60);
  EXPECT_EQ(file.model.drives(), 2);
  EXPECT_EQ(file.model.responses(), 2);
  EXPECT_GT(file.fit.train_samples, 0);
  for (const char* f : {"drive_predict-correct-forward.drv", "response_predict-correct-forward.rsp"}) {
    EXPECT_TRUE(fs::exists(run.spec.directory / f)) << f;
  }
  const std::string csv = io::read_file_bytes((run.spec.directory / "iterations.csv").string());
  EXPECT_NE(csv.find("\npredict-correct-forward,1,"), std::string::npos) << csv;
  EXPECT_NE(run.log.find("forward model H identified: k = 0..60"), std::string::npos);
}

TEST(CampaignForward, OnTheCornersRigTheForwardCorrectionBeatsTheInverseFir) {
  // The nonlinear four-corner vehicle of rigdrive-sim: 4 actuators, 8 responses (body and wheel
  // per corner), so Hinv is a least-squares fit of 4 drives from 8 responses and its correction
  // Hinv * e is not the drive change that best reduces e. psi is off: both strategies correct
  // through their linear part alone, the inverse FIR ("linear") or the forward solve.
  const auto corners = prepare_campaign_in(fresh_dir("forward-corners"), R"([campaign]
name = "corners"
directory = "run"
[rig]
plant = "corners"
[excitation]
duration_s = 60.0
[identification]
kmin = -20
kmax = 60
regularizer = "ridge"
frf = false
[nonlinear]
enabled = false
[target.road]
duration_s = 10.0
[iteration]
strategies = ["linear", "predict-correct-forward"]
max_iterations = 4
tau = 0.001
[forward]
taps = 60
)");
  ASSERT_EQ(corners.rig->drive_channels(), 4);
  ASSERT_EQ(corners.rig->response_channels(), 8);
  std::ostringstream log;
  const auto outcome = campaign::run_campaign(corners.spec, *corners.rig, log);
  std::printf("%s", log.str().c_str());
  const auto& inverse = outcome.strategies.at(0).result;
  const auto& forward = outcome.strategies.at(1).result;
  // Measured: max m_i 0.069 through Hinv, 0.030 through the forward solve, after 4 iterations.
  for (std::size_t i = 1; i < forward.steps.size(); ++i) {
    EXPECT_LT(forward.steps[i].max_error_ratio(), forward.steps[i - 1].max_error_ratio()) << "iteration " << i;
  }
  EXPECT_LT(forward.best_step().max_error_ratio(), 0.6 * inverse.best_step().max_error_ratio());
  EXPECT_LT(forward.best_step().error_ratio.mean(), 0.6 * inverse.best_step().error_ratio.mean());
}
