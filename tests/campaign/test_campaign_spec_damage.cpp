// [iteration] damage_exponent and damage_band: read strictly, and what they default to.
#include "rigdrive/campaign/campaign_spec.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <iterator>
#include <string>

using namespace rigdrive;

namespace {
std::string error_of(const std::string& text) {
  try {
    campaign::parse_campaign_spec(text, "c.toml", "/tmp");
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(CampaignSpecDamage, TheBandAndExponentAreReadStrictly) {
  const auto plain = campaign::parse_campaign_spec("", "c.toml", "/tmp");
  EXPECT_EQ(plain.iteration.damage_exponent, 5.0);
  EXPECT_FALSE(plain.iteration.damage_band.has_value());
  const auto banded = campaign::parse_campaign_spec("[iteration]\ndamage_exponent = 8\ndamage_band = [0.8, 1.25]\n", "c.toml", "/tmp");
  EXPECT_EQ(banded.iteration.damage_exponent, 8.0);
  ASSERT_TRUE(banded.iteration.damage_band.has_value());
  EXPECT_EQ(banded.iteration.damage_band->first, 0.8);
  EXPECT_EQ(banded.iteration.damage_band->second, 1.25);
  EXPECT_NE(error_of("[iteration]\ndamage_band = [1.25, 0.8]\n").find("c.toml:2: key 'iteration.damage_band': must be [low, high]"),
            std::string::npos)
      << error_of("[iteration]\ndamage_band = [1.25, 0.8]\n");
  EXPECT_NE(error_of("[iteration]\ndamage_band = [0.8]\n").find("iteration.damage_band"), std::string::npos);
  EXPECT_NE(error_of("[iteration]\ndamage_exponent = 0\n").find("iteration.damage_exponent"), std::string::npos);
}

// The documented example campaign reads, with the key it documents.
TEST(CampaignSpecDamage, TheExampleCampaignFileDocumentsTheKeys) {
  std::ifstream in(std::string(RIGDRIVE_SOURCE_DIR) + "/config/campaign-trailer.toml");
  const std::string text{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  ASSERT_FALSE(text.empty());
  const auto spec = campaign::parse_campaign_spec(text, "campaign-trailer.toml", "/tmp");
  EXPECT_EQ(spec.iteration.damage_exponent, 5.0);
  EXPECT_NE(text.find("# damage_band = [0.8, 1.25]"), std::string::npos);
}
