// Pre-arm checks: every refusal names channel, sample and limit; a drive inside the limits passes.
#include "trailer_rig.hpp"

#include "rigdrive/rig/drive_check.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

using namespace rigdrive::rig;
using rigdrive::signal::TimeHistory;

namespace {

// The trailer rig with the limits the numbers below are worked out from.
RigConfig two_actuator_rig() {
  return rigdrive::test::trailer_rig({.sample_rate_hz = 200.0,
                                      .ramp_s = 1.0,
                                      .stroke_m = 0.05,
                                      .max_velocity_m_s = 0.5,
                                      .max_acceleration_m_s2 = 50.0});
}

// 2 s of a 1 Hz, 1 cm sine on both channels: well inside every limit
// (v = 2 pi 0.01 = 0.063 m/s, a = 4 pi^2 0.01 = 0.39 m/s^2).
TimeHistory gentle_drive(const RigConfig& rig) {
  TimeHistory d({{"LEFT_Z", "m"}, {"RIGHT_Z", "m"}}, rig.sample_rate_hz, 400);
  for (Eigen::Index k = 0; k < d.samples(); ++k) {
    const double t = static_cast<double>(k) / rig.sample_rate_hz;
    d(k, 0) = 0.01 * std::sin(2.0 * 3.141592653589793 * t);
    d(k, 1) = -d(k, 0);
  }
  return d;
}

}  // namespace

TEST(DriveCheck, GentleDrivePasses) {
  const RigConfig rig = two_actuator_rig();
  const auto refusal = check_drive(gentle_drive(rig), rig);
  EXPECT_FALSE(refusal.has_value()) << refusal->message();
}

TEST(DriveCheck, StrokeRefusalNamesChannelSampleAndLimit) {
  const RigConfig rig = two_actuator_rig();
  TimeHistory d = gentle_drive(rig);
  // A plateau above the stroke reached gently enough that velocity stays in bounds... the stroke
  // check runs before the velocity check, so one high sample is reported as stroke.
  d(123, 1) = 0.051;
  const auto r = check_drive(d, rig);
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(r->channel, "RIGHT_Z");
  EXPECT_EQ(r->sample, 123);
  EXPECT_EQ(r->limit, "stroke_max_m");
  EXPECT_DOUBLE_EQ(r->value, 0.051);
  EXPECT_DOUBLE_EQ(r->limit_value, 0.05);
  EXPECT_NE(r->message().find("RIGHT_Z"), std::string::npos);
  EXPECT_NE(r->message().find("sample 123"), std::string::npos);
  EXPECT_NE(r->message().find("stroke_max_m"), std::string::npos);
}

TEST(DriveCheck, NanAndInfAreRefusedWithTheirSample) {
  const RigConfig rig = two_actuator_rig();
  TimeHistory d = gentle_drive(rig);
  d(7, 0) = std::numeric_limits<double>::quiet_NaN();
  auto r = check_drive(d, rig);
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(r->channel, "LEFT_Z");
  EXPECT_EQ(r->sample, 7);
  EXPECT_EQ(r->limit, "finite (NaN or Inf)");
  d = gentle_drive(rig);
  d(9, 1) = -std::numeric_limits<double>::infinity();
  r = check_drive(d, rig);
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(r->channel, "RIGHT_Z");
  EXPECT_EQ(r->sample, 9);
}

TEST(DriveCheck, VelocityIsTheBackwardDifferenceAtTheRigRate) {
  const RigConfig rig = two_actuator_rig();
  TimeHistory d = gentle_drive(rig);
  // A step of 3 mm between samples 200 and 201: 0.003 * 200 = 0.6 m/s > 0.5 m/s. Samples 201.. all
  // shifted so that only one difference is large; the acceleration check runs later.
  for (Eigen::Index k = 201; k < d.samples(); ++k) d(k, 0) += 0.003;
  const auto r = check_drive(d, rig);
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(r->channel, "LEFT_Z");
  EXPECT_EQ(r->sample, 201);
  EXPECT_EQ(r->limit, "max_velocity_m_s");
  EXPECT_NEAR(r->value, (d(201, 0) - d(200, 0)) * 200.0, 1e-12);
}

TEST(DriveCheck, AccelerationIsTheSecondDifference) {
  RigConfig rig = two_actuator_rig();
  TimeHistory d = gentle_drive(rig);
  // A kink of 1.5 mm at sample 100: velocity jumps by 0.3 m/s (inside 0.5), acceleration
  // (x101 - 2 x100 + x99) fs^2 ~ 0.0015 * 40000 = 60 m/s^2 > 50.
  for (Eigen::Index k = 100; k < d.samples(); ++k) d(k, 1) += 0.0015 * static_cast<double>(k - 99);
  // Keep the drive inside the stroke: the ramp reaches 0.45 m at the end, too far; cut it.
  TimeHistory cut = d.segment(0, 120);
  const auto r = check_drive(cut, rig);
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(r->channel, "RIGHT_Z");
  EXPECT_EQ(r->sample, 99);
  EXPECT_EQ(r->limit, "max_acceleration_m_s2");
  EXPECT_NEAR(r->value, (cut(100, 1) - 2 * cut(99, 1) + cut(98, 1)) * 40000.0, 1e-9);
}

TEST(DriveCheck, RampInFromHoldMustRespectTheLimits) {
  RigConfig rig = two_actuator_rig();
  rig.ramp_in_s = 0.05;  // 4 cm in 50 ms: pi * 0.04 / 0.1 = 1.26 m/s peak
  TimeHistory d = gentle_drive(rig);
  d.data().col(0).array() += 0.04;
  d.data().col(0).array() = d.data().col(0).array().min(0.0499);
  const auto r = check_drive(d, rig);
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(r->channel, "LEFT_Z");
  EXPECT_EQ(r->sample, 0);
  EXPECT_NE(r->limit.find("ramp-in velocity"), std::string::npos) << r->limit;
}

TEST(DriveCheck, BusLoadOverTheLimitIsRefused) {
  RigConfig rig = two_actuator_rig();
  // PROTOCOL.md: 4 actuators and 12 responses at 409.6 Hz does not fit classic CAN.
  rig.sample_rate_hz = 409.6;
  rig.actuators.resize(4);
  for (int i = 0; i < 4; ++i) {
    rig.actuators[i].name = "A" + std::to_string(i);
    rig.actuators[i].node = static_cast<std::uint8_t>(i + 1);
  }
  rig.responses.clear();
  for (int j = 0; j < 12; ++j) rig.responses.push_back({"R" + std::to_string(j), "m", static_cast<std::uint8_t>(j + 1)});
  validate(rig);
  TimeHistory d(rigdrive::signal::numbered_channels(4, "m"), 409.6, 10);
  const auto r = check_drive(d, rig);
  ASSERT_TRUE(r.has_value());
  EXPECT_NE(r->limit.find("bus_load"), std::string::npos);
  EXPECT_GT(r->value, 0.70);
  EXPECT_DOUBLE_EQ(r->limit_value, 0.70);
}

TEST(DriveCheck, WrongRateAndWrongChannelsAreRefused) {
  const RigConfig rig = two_actuator_rig();
  TimeHistory d({{"LEFT_Z", "m"}, {"RIGHT_Z", "m"}}, 204.8, 10);
  auto r = check_drive(d, rig);
  ASSERT_TRUE(r.has_value());
  EXPECT_NE(r->limit.find("sample_rate_hz"), std::string::npos);
  TimeHistory three(rigdrive::signal::numbered_channels(3, "m"), 200.0, 10);
  EXPECT_THROW(check_drive(three, rig), std::invalid_argument);
}

TEST(DriveCheck, ChannelsAreMatchedByNameWhenTheyCan) {
  const RigConfig rig = two_actuator_rig();
  TimeHistory d({{"RIGHT_Z", "m"}, {"LEFT_Z", "m"}}, 200.0, 4);
  const auto map = map_drive_channels(d, rig);
  ASSERT_EQ(map.size(), 2U);
  EXPECT_EQ(map[0], 1);
  EXPECT_EQ(map[1], 0);
}

TEST(RigConfigValidate, NamesTheActuatorAndTheField) {
  RigConfig rig = two_actuator_rig();
  rig.actuators[1].node = 1;
  try {
    validate(rig);
    FAIL() << "duplicate node accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("RIGHT_Z"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("node"), std::string::npos) << e.what();
  }
  rig = two_actuator_rig();
  rig.actuators[0].hold_position_m = 0.2;
  EXPECT_THROW(validate(rig), std::invalid_argument);
}
