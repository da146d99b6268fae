// The nCode file in tests/data/rpc3 was written by a tool no one on this project wrote; its README
// lists what a correct reader finds. Every listed value is checked here, plus nCode's own
// statistics stored in the header (NCODE_STAT1_CHAN_n: max, min, mean, sd, rms).

#include "rigdrive/io/rpc3.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

namespace rigdrive::io {
namespace {

const std::string kNcodeFile = std::string(RIGDRIVE_TEST_DATA_DIR) + "/rpc3/ncode-5ch-250hz.rsp";

struct Expected {
  const char* desc;
  const char* units;
  double max, min, mean, rms;
};
// From tests/data/README.md.
const Expected kExpected[5] = {
    {"FDO_54xLoc_sh", "N", 241.96, -220.723, 12.8782, 70.1318},
    {"ACC_76zGlob", "m/s^2", 115.302, 88.1331, 99.7333, 99.877},
    {"FFG_78zGlob", "N", 123.996, 93.5035, 107.843, 108.013},
    {"FAD_7yknc", "N", 155.183, 103.831, 125.41, 125.717},
    {"D_23magLo", "mm", 1001.47, -85.5771, 392.085, 438.467},
};

// The README prints 6 significant digits; allow one unit in the last printed digit.
void expect_printed(double actual, double printed, const char* what, int ch) {
  const double digits = std::floor(std::log10(std::fabs(printed)));
  const double ulp = std::pow(10.0, digits - 5);
  EXPECT_NEAR(actual, printed, ulp) << what << " of channel " << ch;
}

TEST(Rpc3Ncode, HeaderFacts) {
  const Rpc3File f = read_rpc3(kNcodeFile);
  EXPECT_EQ(f.layout.format, "BINARY");
  EXPECT_EQ(f.layout.endian, Rpc3Endian::Little);
  EXPECT_EQ(f.layout.header_blocks, 18);
  EXPECT_EQ(f.header.get("NUM_PARAMS"), "59");
  EXPECT_EQ(f.header.size(), 59u);
  EXPECT_EQ(f.header.get("FILE_TYPE"), "TIME_HISTORY");
  EXPECT_EQ(f.layout.time_type, "RESPONSE");
  EXPECT_EQ(f.header.get("DELTA_T"), "4.000000E-03");
  EXPECT_DOUBLE_EQ(f.history.sample_rate(), 250.0);
  EXPECT_EQ(f.layout.channels, 5);
  EXPECT_EQ(f.history.channels(), 5);
  EXPECT_EQ(f.layout.pts_per_frame, 1024);
  EXPECT_EQ(f.layout.pts_per_group, 2048);
  EXPECT_EQ(f.layout.frames, 2);
  EXPECT_EQ(f.history.samples(), 2 * 1024);
  EXPECT_FALSE(f.header.contains("DATA_TYPE"));
  EXPECT_EQ(f.layout.data_type, Rpc3DataType::ShortInteger);
  EXPECT_FALSE(f.header.contains("INT_FULL_SCALE"));
  EXPECT_EQ(f.layout.int_full_scale, 32752);
  EXPECT_FALSE(f.layout.last_group_short);
  EXPECT_TRUE(f.warnings.empty());
  // Vendor keys are kept, in file order.
  EXPECT_EQ(f.header.records()[9].key, "DATE");
  EXPECT_TRUE(f.header.contains("NCODE_STAT1_CHAN_3"));
  EXPECT_EQ(f.header.records().back().key, "NCODE_STAT_DATE");
  EXPECT_DOUBLE_EQ(f.scales[0], 7.384259E-03);
  EXPECT_DOUBLE_EQ(f.upper_limits[4], 1.0);
  EXPECT_DOUBLE_EQ(f.lower_limits[4], -1.0);
}

TEST(Rpc3Ncode, ChannelsMatchTheListedValues) {
  const Rpc3File f = read_rpc3(kNcodeFile);
  for (int c = 0; c < 5; ++c) {
    const Expected& e = kExpected[c];
    EXPECT_EQ(f.history.info(c).name, e.desc);
    EXPECT_EQ(f.history.info(c).unit, e.units);
    const auto x = f.history.channel(c);
    expect_printed(x.maxCoeff(), e.max, "max", c + 1);
    expect_printed(x.minCoeff(), e.min, "min", c + 1);
    expect_printed(x.mean(), e.mean, "mean", c + 1);
    expect_printed(std::sqrt(x.squaredNorm() / static_cast<double>(x.size())), e.rms, "rms", c + 1);
  }
}

TEST(Rpc3Ncode, AgreesWithNcodesOwnStatistics) {
  // nCode computed these from its own (float) data before quantizing to int16, so they agree to
  // within quantization, not exactly. nCode scaled each channel's peak to the full int16 range
  // (241.96741 / 7.384259E-03 = 32768.0) and the peak then clipped to 32767: up to two steps.
  const Rpc3File f = read_rpc3(kNcodeFile);
  for (int c = 0; c < 5; ++c) {
    std::stringstream s(*f.header.get("NCODE_STAT1_CHAN_" + std::to_string(c + 1)));
    double v[5];
    char comma = 0;
    s >> v[0] >> comma >> v[1] >> comma >> v[2] >> comma >> v[3] >> comma >> v[4];
    ASSERT_TRUE(s) << "channel " << c + 1;
    const auto x = f.history.channel(c);
    const double step = 2.0 * f.scales[static_cast<std::size_t>(c)];
    EXPECT_NEAR(x.maxCoeff(), v[0], step) << c + 1;
    EXPECT_NEAR(x.minCoeff(), v[1], step) << c + 1;
    EXPECT_NEAR(x.mean(), v[2], step) << c + 1;
    EXPECT_NEAR(std::sqrt(x.squaredNorm() / static_cast<double>(x.size())), v[4], step) << c + 1;
  }
}

}  // namespace
}  // namespace rigdrive::io
