// Every duration and rate of the rig configuration is bounded to what a rig can mean, so the
// arithmetic on them (ramp ticks, recording sizes, the play size cap) cannot overflow: a ramp is
// at least 4 periods and at most 600 s, a drive 1 s .. 24 h, timeouts at most 60 s.

#include "rigdrive/daemon/play_job.hpp"
#include "rigdrive/link/control_protocol.hpp"
#include "rigdrive/rig/rig_config_file.hpp"

#include <gtest/gtest.h>

#include <limits>

using namespace rigdrive::daemon;
using namespace rigdrive::rig;

namespace {
std::string error_of(const std::string& playback) {
  try {
    parse_rig_config("[playback]\n" + playback + "\n[[actuator]]\nname = \"A\"\n", "bounds.toml");
  } catch (const rigdrive::config::ConfigFileError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(ConfigBounds, RampsAreAFewPeriodsToMinutes) {
  // The values: a one-sample step to hold, and an int overflow of the ramp's ticks (1e12,
  // refused by the reader already, with its line: test_config_reader_bounds.cpp); here the ramp
  // bounds of validate(), between the reader's 3600 s cap and the ramp's own.
  for (const char* bad : {"ramp_out_s = 1e-300", "ramp_out_s = 1000", "ramp_out_s = 0.019", "ramp_out_s = 600.5"}) {
    const std::string e = error_of(bad);
    EXPECT_NE(e.find("bounds.toml: rig configuration: playback.ramp_out_s must be 0.0195312 s (4 sample periods) .. 600 s"),
              std::string::npos)
        << bad << ": " << e;
  }
  for (const char* bad : {"ramp_in_s = 1000", "ramp_in_s = 1e-300"}) {
    const std::string e = error_of(bad);
    EXPECT_NE(e.find("playback.ramp_in_s must be 0 or 0.0195312 s (4 sample periods) .. 600 s"), std::string::npos)
        << bad << ": " << e;
  }
  // The bounds themselves are allowed: 4 periods at 204.8 Hz is exactly 0.01953125 s.
  EXPECT_EQ(error_of("ramp_in_s = 0.01953125\nramp_out_s = 600.0"), "");
  EXPECT_EQ(error_of("ramp_in_s = 0"), "");
  // At another rate the lower bound moves with the period.
  EXPECT_NE(error_of("sample_rate_hz = 1000\nramp_out_s = 0.0039").find("0.004 s (4 sample periods)"), std::string::npos);
  EXPECT_EQ(error_of("sample_rate_hz = 1000\nramp_out_s = 0.004"), "");
}

TEST(ConfigBounds, RatesDrivesAndTimeoutsAreBounded) {
  EXPECT_NE(error_of("sample_rate_hz = 50000").find("playback.sample_rate_hz must be 1 .. 20000 Hz"), std::string::npos);
  EXPECT_NE(error_of("max_drive_s = 0.5").find("playback.max_drive_s must be 1 .. 86400 s"), std::string::npos);
  EXPECT_NE(error_of("max_drive_s = 1e30").find("playback.max_drive_s"), std::string::npos);
  EXPECT_NE(error_of("heartbeat_timeout_s = 100").find("playback.heartbeat_timeout_s must be > 0 and at most 60 s"),
            std::string::npos);
  EXPECT_NE(error_of("lockstep_timeout_s = 61").find("playback.lockstep_timeout_s"), std::string::npos);
  EXPECT_EQ(error_of("max_drive_s = 86400"), "");
}

TEST(ConfigBounds, ArithmeticOnTheBoundsFits) {
  RigConfig rig;
  rig.actuators.resize(1);
  rig.actuators[0].name = "A";
  rig.sample_rate_hz = config_bounds::max_sample_rate_hz;
  rig.ramp_in_s = rig.ramp_out_s = config_bounds::max_ramp_s;
  rig.max_drive_s = config_bounds::max_drive_s;
  validate(rig);
  EXPECT_EQ(rig.ramp_ticks(rig.ramp_out_s), 12000000);
  // The play cap saturates at the protocol's blob limit instead of wrapping.
  EXPECT_EQ(max_drive_bytes(rig), rigdrive::link::max_blob_bytes);
  // Past the bounds ramp_ticks refuses instead of wrapping to a negative int.
  EXPECT_THROW(rig.ramp_ticks(1e12), std::invalid_argument);
  EXPECT_THROW(rig.ramp_ticks(std::numeric_limits<double>::infinity()), std::invalid_argument);
}
