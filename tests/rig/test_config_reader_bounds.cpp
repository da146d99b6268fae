// Numbers that parse but cannot be what the rig means: a time of 1e300 s becomes an overflowing
// nanosecond clock, a rate of 1e300 Hz a zero period. Refused by the reader, naming file, line
// and key.
#include "rigdrive/rig/rig_config_file.hpp"

#include <gtest/gtest.h>

using namespace rigdrive::rig;

namespace {

std::string error_of(const std::string& playback) {
  try {
    parse_rig_config("[playback]\n" + playback + "\n[[actuator]]\nname = \"A\"\n", "rig.toml");
  } catch (const rigdrive::config::ConfigFileError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(ConfigReaderBounds, HugeTimesAndRatesNameFileLineAndKey) {
  for (const std::string key : {"heartbeat_timeout_s", "lockstep_timeout_s", "ramp_out_s", "ramp_in_s"}) {
    const std::string e = error_of(key + " = 1e300");
    EXPECT_NE(e.find("rig.toml:2"), std::string::npos) << e;
    EXPECT_NE(e.find("playback." + key), std::string::npos) << e;
    EXPECT_NE(e.find("at most 3600"), std::string::npos) << e;
  }
  const std::string rate = error_of("sample_rate_hz = 1e300");
  EXPECT_NE(rate.find("playback.sample_rate_hz"), std::string::npos) << rate;
  EXPECT_NE(rate.find("at most 100000"), std::string::npos) << rate;
  EXPECT_EQ(error_of("heartbeat_timeout_s = 30.0"), "");
}
