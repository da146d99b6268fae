// A drive another tool wrote (DELTA_T at 7 significant digits, either rounding) passes the
// daemon's pre-arm check on a 204.8 Hz rig; one 0.1 % off is refused, and the refusal prints two
// rates that read differently. The drives go through the real RPC III reader, as the daemon's
// control socket hands them on.
#include "rigdrive/daemon/drive_check.hpp"
#include "rigdrive/io/rpc3.hpp"
#include "rpc3_records.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

using namespace rigdrive;
using namespace rigdrive::daemon;

namespace {

RigConfig rig_at_204_8() {
  RigConfig rig;
  rig.sample_rate_hz = 204.8;
  rig.ramp_in_s = 1.0;
  rig.ramp_out_s = 1.0;
  for (int i = 0; i < 2; ++i) {
    ActuatorConfig a;
    a.name = i == 0 ? "LEFT_Z" : "RIGHT_Z";
    a.node = static_cast<std::uint8_t>(i + 1);
    a.stroke_min_m = -0.05;
    a.stroke_max_m = 0.05;
    a.max_velocity_m_s = 0.5;
    a.max_acceleration_m_s2 = 50.0;
    rig.actuators.push_back(a);
  }
  rig.responses.push_back({"LEFT_ACC", "m/s^2", 1});
  rig.responses.push_back({"RIGHT_ACC", "m/s^2", 2});
  validate(rig);
  return rig;
}

// 2 s of a gentle 1 Hz, 1 cm sine, written by our writer and then given `delta_t` as its DELTA_T.
signal::TimeHistory drive_read_with_delta_t(const std::string& delta_t) {
  signal::TimeHistory d({{"LEFT_Z", "m"}, {"RIGHT_Z", "m"}}, 204.8, 410);
  for (Eigen::Index k = 0; k < d.samples(); ++k) {
    d(k, 0) = 0.01 * std::sin(2.0 * std::numbers::pi * static_cast<double>(k) / 204.8);
    d(k, 1) = -d(k, 0);
  }
  io::Rpc3WriteOptions o;
  o.date = "";
  std::vector<std::uint8_t> bytes = io::encode_rpc3(d, o);
  test::rpc3_set_value(bytes, "DELTA_T", delta_t);
  return io::read_rpc3_from_memory(bytes, "the drive sent over the control socket").history;
}

}  // namespace

TEST(DriveRate, SevenDigitDeltaTOfTheRigsRatePlaysEitherRounding) {
  const RigConfig rig = rig_at_204_8();
  for (const std::string text : {"4.882812E-03", "4.882813E-03", "4.8828125E-03"}) {
    const auto refusal = check_drive(drive_read_with_delta_t(text), rig);
    EXPECT_FALSE(refusal.has_value()) << text << ": " << refusal->message();
  }
}

TEST(DriveRate, ATenthOfAPercentOffIsRefusedWithRatesThatDiffer) {
  const RigConfig rig = rig_at_204_8();
  // 204.8 x 0.999 = 204.5952 Hz, DELTA_T 4.887700E-03; and 0.1 % fast, 205.0048 Hz, DELTA_T 4.877935E-03.
  for (const auto& [text, shown] : {std::pair{"4.887700E-03", "204.595"}, std::pair{"4.877935E-03", "205.005"}}) {
    const auto refusal = check_drive(drive_read_with_delta_t(text), rig);
    ASSERT_TRUE(refusal.has_value()) << text;
    const std::string m = refusal->message();
    EXPECT_NE(m.find("sample_rate_hz"), std::string::npos) << m;
    EXPECT_NE(m.find(std::string("value ") + shown + " against limit 204.8"), std::string::npos) << m;
  }
  // Values that agree to 6 digits still read as two different numbers.
  DriveRefusal close{"", -1, "sample_rate_hz (drive rate vs rig rate, Hz)", 204.8 * (1 + 3e-7), 204.8};
  EXPECT_NE(close.message().find("value 204.8001 against limit 204.8"), std::string::npos) << close.message();
}
