// The configuration file: the shipped example parses; errors name the line and the key.
#include "rigdrive/rig/rig_config_file.hpp"

#include <gtest/gtest.h>

using namespace rigdrive::rig;

namespace {
std::string error_of(const std::string& text) {
  try {
    parse_rig_config(text, "test.toml");
  } catch (const rigdrive::config::ConfigFileError& e) {
    return e.what();
  }
  return "";
}
const char* minimal = "[[actuator]]\nname = \"A\"\n";
}  // namespace

TEST(ConfigFile, ShippedExampleParses) {
  const RigConfig c = load_rig_config(std::string(RIGDRIVE_TEST_SCRIPTS_DIR) + "/../../config/rigdrive.toml");
  ASSERT_EQ(c.actuators.size(), 2U);
  EXPECT_EQ(c.actuators[1].name, "RIGHT_Z");
  EXPECT_EQ(c.actuators[1].node, 2);
  EXPECT_DOUBLE_EQ(c.sample_rate_hz, 204.8);
  EXPECT_EQ(c.pacing, Pacing::realtime);
  ASSERT_EQ(c.responses.size(), 2U);
  EXPECT_EQ(c.responses[0].unit, "m/s^2");
  EXPECT_EQ(c.lcm_url, "udpm://239.255.76.67:7667?ttl=0");
}

TEST(ConfigFile, DefaultsFillEverythingButTheActuators) {
  const RigConfig c = parse_rig_config(minimal, "m.toml");
  EXPECT_EQ(c.actuators[0].node, 1);
  EXPECT_EQ(c.rt_priority, 80);
  EXPECT_EQ(c.max_consecutive_lost, 3);
}

TEST(ConfigFile, UnknownKeyNamesLineAndKey) {
  const std::string e = error_of(std::string(minimal) + "\n[playback]\nramp_outs = 2\n");
  EXPECT_NE(e.find("test.toml:5"), std::string::npos) << e;
  EXPECT_NE(e.find("playback.ramp_outs"), std::string::npos) << e;
  EXPECT_NE(e.find("unknown key"), std::string::npos) << e;
}

TEST(ConfigFile, BadValuesNameLineAndKey) {
  std::string e = error_of(std::string(minimal) + "[playback]\nramp_out_s = 0\n");
  EXPECT_NE(e.find("test.toml:4"), std::string::npos) << e;
  EXPECT_NE(e.find("playback.ramp_out_s"), std::string::npos) << e;
  e = error_of(std::string(minimal) + "[playback]\npacing = \"fast\"\n");
  EXPECT_NE(e.find("playback.pacing"), std::string::npos) << e;
  e = error_of("[[actuator]]\nname = \"A\"\nnode = 40\n");
  EXPECT_NE(e.find("test.toml:3"), std::string::npos) << e;
  EXPECT_NE(e.find("actuator[0].node"), std::string::npos) << e;
  e = error_of("[[actuator]]\nname = \"A\"\nstroke_max_m = \"big\"\n");
  EXPECT_NE(e.find("must be a number"), std::string::npos) << e;
  e = error_of("[rt]\npriority = 50\n");
  EXPECT_NE(e.find("actuator"), std::string::npos) << e;
}

TEST(ConfigFile, SyntaxErrorNamesTheLine) {
  const std::string e = error_of(std::string(minimal) + "[can\n");
  EXPECT_NE(e.find("test.toml:3"), std::string::npos) << e;
}

TEST(ConfigFile, AMisspeltKeyIsNamedAsUnknownNotAsTheKeyItLeavesMissing) {
  std::string e = error_of("[[actuator]]\nnmae = \"A\"\n");
  EXPECT_EQ(e.rfind("test.toml:2: key 'actuator[0].nmae': unknown key (known: hold_position_m, ", 0), 0u) << e;
  e = error_of("[[actuators]]\nname = \"A\"\n");
  EXPECT_EQ(e.rfind("test.toml:1: key 'actuators': unknown key (known: actuator, can, ", 0), 0u) << e;
  e = error_of(std::string(minimal) + "[[response]]\nnaem = \"R\"\n");
  EXPECT_NE(e.find("key 'response[0].naem': unknown key"), std::string::npos) << e;
}
