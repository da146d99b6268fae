// A drive another tool wrote (DELTA_T at 7 significant digits, either rounding) passes the
// daemon's pre-arm check on a 204.8 Hz rig; one 0.1 % off is refused, and the refusal prints two
// rates that read differently. The drives go through the real RPC III reader, as the daemon's
// control socket hands them on.
#include "engine_rig.hpp"
#include "rigdrive/io/rpc3.hpp"
#include "rigdrive/rig/drive_check.hpp"
#include "rpc3_records.hpp"

#include <gtest/gtest.h>

using namespace rigdrive;
using namespace rigdrive::daemon;
using namespace rigdrive::rig;

namespace {

// The engine tests' smooth drive (2 s, 1 cm), written by our writer and then given `delta_t` as
// its DELTA_T.
signal::TimeHistory drive_read_with_delta_t(const std::string& delta_t) {
  io::Rpc3WriteOptions o;
  o.date = "";
  std::vector<std::uint8_t> bytes = io::encode_rpc3(test::smooth_drive(2.0), o);
  test::rpc3_set_value(bytes, "DELTA_T", delta_t);
  return io::read_rpc3_from_memory(bytes, "the drive sent over the control socket").history;
}

}  // namespace

TEST(DriveRate, SevenDigitDeltaTOfTheRigsRatePlaysEitherRounding) {
  const RigConfig rig = test::trailer_rig();
  for (const std::string text : {"4.882812E-03", "4.882813E-03", "4.8828125E-03"}) {
    const auto refusal = check_drive(drive_read_with_delta_t(text), rig);
    EXPECT_FALSE(refusal.has_value()) << text << ": " << refusal->message();
  }
}

TEST(DriveRate, ATenthOfAPercentOffIsRefusedWithRatesThatDiffer) {
  const RigConfig rig = test::trailer_rig();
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
