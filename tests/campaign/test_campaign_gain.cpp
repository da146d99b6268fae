// [iteration] gain and [nonlinear] residual_focus in the campaign file: read strictly, and the
// shipped rough-road preset reads with them.

#include "campaign_test_support.hpp"

#include "rigdrive/campaign/campaign_spec.hpp"

#include <gtest/gtest.h>

#include <filesystem>

using namespace rigdrive;
using namespace rigdrive::campaign::testing;
namespace fs = std::filesystem;

TEST(CampaignGain, UnsetMeansFullStepsAndGainTurnsTheScheduleOn) {
  EXPECT_FALSE(campaign::parse_campaign_spec("", "c.toml", "/tmp").iteration.gain.has_value());
  const auto spec = campaign::parse_campaign_spec("[iteration]\ngain = 0.6\ngain_bands_hz = [5.0]\ngain_segment_s = 2.0\n", "c.toml", "/tmp");
  ASSERT_TRUE(spec.iteration.gain.has_value());
  EXPECT_EQ(spec.iteration.gain->initial, 0.6);
  EXPECT_EQ(spec.iteration.gain->band_edges_hz, std::vector<double>{5.0});
  EXPECT_EQ(spec.iteration.gain->segment_s, 2.0);
  const auto defaults = campaign::parse_campaign_spec("[iteration]\ngain = 0.7\n", "c.toml", "/tmp");
  EXPECT_EQ(defaults.iteration.gain->band_edges_hz, (std::vector<double>{4.0, 12.0}));
  EXPECT_EQ(defaults.iteration.gain->segment_s, 0.5);
}

TEST(CampaignGain, BadGainKeysNameFileLineAndKey) {
  EXPECT_NE(error_of("[iteration]\ngain = 1.5\n").find("c.toml:2: key 'iteration.gain': must be in (0, 1]"), std::string::npos)
      << error_of("[iteration]\ngain = 1.5\n");
  EXPECT_NE(error_of("[iteration]\ngain_segment_s = 1.0\n").find("c.toml:2: key 'iteration.gain_segment_s': needs iteration.gain"),
            std::string::npos)
      << error_of("[iteration]\ngain_segment_s = 1.0\n");
  EXPECT_NE(error_of("[iteration]\ngain = 0.5\ngain_bands_hz = [10.0, 10.5]\n").find("key 'iteration.gain_bands_hz'"), std::string::npos);
  EXPECT_NE(error_of("[nonlinear]\nresidual_focus = 1.5\n").find("key 'nonlinear.residual_focus'"), std::string::npos)
      << error_of("[nonlinear]\nresidual_focus = 1.5\n");
}

TEST(CampaignGain, TheRoughRoadPresetReads) {
  const auto spec = campaign::load_campaign_spec(fs::path(RIGDRIVE_SOURCE_DIR) / "config/campaign-rough-road.toml");
  ASSERT_TRUE(spec.iteration.gain.has_value());
  EXPECT_EQ(spec.iteration.gain->initial, 0.7);
  ASSERT_TRUE(spec.target.road.has_value());
  EXPECT_EQ(spec.target.road->bumps, 20);
  // And the documented example still reads.
  EXPECT_NO_THROW(campaign::load_campaign_spec(fs::path(RIGDRIVE_SOURCE_DIR) / "config/campaign-trailer.toml"));
}
