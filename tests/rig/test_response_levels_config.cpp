// Response warning and abort levels in the configuration file: read per [[response]], defaults
// off; a negative level, an abort level not above the warning level, a count out of range or a
// count without its level, and an unknown key are refused with file:line:key.
#include "rigdrive/rig/rig_config_file.hpp"

#include <gtest/gtest.h>

using namespace rigdrive::rig;

namespace {

std::string error_of(const std::string& text) {
  try {
    parse_rig_config(text, "levels.toml");
  } catch (const rigdrive::config::ConfigFileError& e) {
    return e.what();
  }
  return "";
}

// Line 6 is the first key after `unit`: the levels under test go there.
std::string rig_with_response(const std::string& keys) {
  return "[[actuator]]\nname = \"A\"\n[[response]]\nname = \"R\"\nunit = \"m/s^2\"\n" + keys;
}

void expect_refused(const std::string& keys, const std::string& line, const std::string& key, const std::string& why) {
  const std::string e = error_of(rig_with_response(keys));
  EXPECT_NE(e.find("levels.toml:" + line), std::string::npos) << keys << " -> " << e;
  EXPECT_NE(e.find("response[0]." + key), std::string::npos) << keys << " -> " << e;
  EXPECT_NE(e.find(why), std::string::npos) << keys << " -> " << e;
}

}  // namespace

TEST(ResponseLevelsConfig, ReadPerChannelAndOffByDefault) {
  const RigConfig off = parse_rig_config(rig_with_response(""), "levels.toml");
  EXPECT_EQ(off.responses[0].warning_level, 0.0);
  EXPECT_EQ(off.responses[0].abort_level, 0.0);
  EXPECT_EQ(off.responses[0].warning_count, 1);
  EXPECT_EQ(off.responses[0].abort_count, 1);
  const RigConfig c = parse_rig_config(
      rig_with_response("warning_level = 30.0\nabort_level = 50\nwarning_count = 2\nabort_count = 4\n"), "levels.toml");
  EXPECT_EQ(c.responses[0].warning_level, 30.0);
  EXPECT_EQ(c.responses[0].abort_level, 50.0);
  EXPECT_EQ(c.responses[0].warning_count, 2);
  EXPECT_EQ(c.responses[0].abort_count, 4);
  // Either level alone.
  EXPECT_EQ(parse_rig_config(rig_with_response("abort_level = 5.0\n"), "l").responses[0].abort_level, 5.0);
  EXPECT_EQ(parse_rig_config(rig_with_response("warning_level = 5.0\n"), "l").responses[0].warning_level, 5.0);
}

TEST(ResponseLevelsConfig, BadLevelsAreRefusedWithLineAndKey) {
  expect_refused("abort_level = -1.0\n", "6", "abort_level", ">= 0");
  expect_refused("warning_level = -0.5\n", "6", "warning_level", ">= 0");
  expect_refused("warning_level = \"high\"\n", "6", "warning_level", "must be a number");
  expect_refused("warning_level = 50.0\nabort_level = 30.0\n", "7", "abort_level", "above warning_level");
  expect_refused("warning_level = 50.0\nabort_level = 50.0\n", "7", "abort_level", "above warning_level");
  expect_refused("abort_level = 50.0\nabort_count = 0\n", "7", "abort_count", "1..100000");
  expect_refused("warning_level = 5.0\nwarning_count = 2.5\n", "7", "warning_count", "integer");
  expect_refused("abort_count = 3\n", "6", "abort_count", "no abort_level");
  expect_refused("warning_count = 3\n", "6", "warning_count", "no warning_level");
  expect_refused("abort_levle = 3\n", "6", "abort_levle", "unknown key");
}

TEST(ResponseLevelsConfig, ValidateRefusesWhatTheFileWould) {
  RigConfig c = parse_rig_config(rig_with_response(""), "levels.toml");
  c.responses[0].warning_level = 10.0;
  c.responses[0].abort_level = 5.0;
  EXPECT_THROW(validate(c), std::invalid_argument);
  c.responses[0].abort_level = 20.0;
  EXPECT_NO_THROW(validate(c));
  c.responses[0].abort_count = 0;
  EXPECT_THROW(validate(c), std::invalid_argument);
}
