// Files in tests/data/rpc3/ were written by tests/io/rpc3_reference.py (make-test-files), an
// independent writer, in layouts our own writer does not produce by default: big-endian float
// with a short last group, little-endian int16 without a DATA_TYPE key and with
// INT_FULL_SCALE=32767 and vendor keys, FORMAT=BINARY drive padded with the last value. Every
// sample follows a formula (rpc3_reference.py: test_value) evaluated here.

#include "rigdrive/io/rpc3.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace rigdrive::io {
namespace {

const std::string kDir = std::string(RIGDRIVE_TEST_DATA_DIR) + "/rpc3/";

double int_counts(int channel, Eigen::Index i) {
  return static_cast<double>(((i * 7 + channel * 1000) % 20001) - 10000);
}
float float_value(int channel, Eigen::Index i) {
  return static_cast<float>(100.0 * std::sin(0.01 * static_cast<double>(i) * channel) + channel);
}

TEST(Rpc3ThirdParty, BigEndianFloatShortLastGroup) {
  const Rpc3File f = read_rpc3(kDir + "py-big-float-short.tim");
  EXPECT_EQ(f.layout.endian, Rpc3Endian::Big);
  EXPECT_EQ(f.layout.data_type, Rpc3DataType::FloatingPoint);
  EXPECT_TRUE(f.layout.last_group_short);
  EXPECT_EQ(f.layout.groups, 2);
  ASSERT_EQ(f.history.samples(), 5 * 256);
  ASSERT_EQ(f.history.channels(), 3);
  EXPECT_EQ(f.history.sample_rate(), 512.0);
  EXPECT_EQ(f.history.info(2).name, "Channel 3 test");  // quotes of a multi-word DESC removed
  EXPECT_EQ(f.history.info(2).unit, "kN");
  for (int c = 1; c <= 3; ++c) {
    for (Eigen::Index i = 0; i < f.history.samples(); ++i) {
      ASSERT_FLOAT_EQ(static_cast<float>(f.history(i, c - 1)), float_value(c, i)) << "channel " << c << " sample " << i;
    }
  }
}

TEST(Rpc3ThirdParty, LittleEndianIntWithoutDataTypeZeroPadded) {
  const Rpc3File f = read_rpc3(kDir + "py-little-int-zeros.rsp");
  EXPECT_EQ(f.layout.data_type, Rpc3DataType::ShortInteger);
  EXPECT_FALSE(f.header.contains("DATA_TYPE"));
  EXPECT_EQ(f.layout.int_full_scale, 32767);
  EXPECT_FALSE(f.layout.last_group_short);
  EXPECT_EQ(f.layout.frames, 3);  // not a multiple of the 2 frames per group
  EXPECT_EQ(f.header.get("VENDOR_KEY"), "kept as is");
  EXPECT_EQ(f.header.get("PARENT_1"), "C:/TEST/DATA/POT.RSP");
  ASSERT_EQ(f.history.samples(), 3 * 512);
  ASSERT_EQ(f.history.channels(), 5);
  for (int c = 1; c <= 5; ++c) {
    const double scale = 1.0e-3 * c;
    for (Eigen::Index i = 0; i < f.history.samples(); ++i) {
      ASSERT_NEAR(f.history(i, c - 1), int_counts(c, i) * scale, 1e-12) << "channel " << c << " sample " << i;
    }
  }
}

TEST(Rpc3ThirdParty, BinaryDrivePaddedWithLastValue) {
  const Rpc3File f = read_rpc3(kDir + "py-binary-int-lastvalue.drv");
  EXPECT_EQ(f.layout.format, "BINARY");
  EXPECT_EQ(f.layout.time_type, "DRIVE");
  EXPECT_EQ(f.layout.groups, 1);
  ASSERT_EQ(f.history.samples(), 3 * 256);  // one group of 8 frames holds only 3
  for (Eigen::Index i = 0; i < f.history.samples(); ++i) {
    ASSERT_NEAR(f.history(i, 0), int_counts(1, i) * 2.5e-5, 1e-15) << i;
  }
}

}  // namespace
}  // namespace rigdrive::io
