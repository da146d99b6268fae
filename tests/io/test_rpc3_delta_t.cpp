// DELTA_T as other tools write it: MTS and nCode give 7 significant digits, so the reader knows
// the rate to half a unit in the 7th digit and says so (rate_precision); the writer gives the
// digits the rate needs to read back exactly, and keeps a 7-digit file at 7 digits.
#include "io_test_support.hpp"
#include "io/number_text.hpp"
#include "rigdrive/io/rpc3.hpp"
#include "rigdrive/signal/sample_rate.hpp"
#include "rpc3_records.hpp"

#include <gtest/gtest.h>

namespace rigdrive::io {
namespace {

// A 204.8 Hz drive as a 7-digit tool writes it: our bytes with DELTA_T replaced by `text`.
Rpc3File drive_with_delta_t(const std::string& text) {
  Rpc3WriteOptions o;
  o.date = "";
  std::vector<std::uint8_t> b = encode_rpc3(test::test_history(2, 300, 204.8), o);
  rigdrive::test::rpc3_set_value(b, "DELTA_T", text);
  return read_rpc3_from_memory(b, "seven-digits.drv");
}

}  // namespace

TEST(Rpc3DeltaT, TheLastDigitOfTheTextIsItsPrecision) {
  EXPECT_DOUBLE_EQ(*detail::last_digit_unit("4.882812E-03"), 1e-9);
  EXPECT_DOUBLE_EQ(*detail::last_digit_unit(" 0.004 "), 1e-3);
  EXPECT_DOUBLE_EQ(*detail::last_digit_unit("4E-3"), 1e-3);
  EXPECT_DOUBLE_EQ(*detail::last_digit_unit("4.8828125D-03"), 1e-10);
  EXPECT_DOUBLE_EQ(*detail::last_digit_unit("+25"), 1.0);
  EXPECT_FALSE(detail::last_digit_unit("abc").has_value());
  EXPECT_FALSE(detail::last_digit_unit("4.8E-03x").has_value());
  EXPECT_FALSE(detail::last_digit_unit("").has_value());
}

TEST(Rpc3DeltaT, SevenDigitsOfA204Point8HzDriveReadAsTheRigsRateEitherRounding) {
  for (const std::string text : {"4.882812E-03", "4.882813E-03"}) {
    const Rpc3File f = drive_with_delta_t(text);
    EXPECT_NE(f.history.sample_rate(), 204.8) << text;  // 204.80004 or 204.79996 Hz as the text says
    EXPECT_NEAR(f.history.rate_precision(), 0.5e-9 / 4.8828e-3, 1e-10) << text;
    EXPECT_TRUE(signal::same_rate(f.history, 204.8)) << text;
  }
  // 0.1 % off (204.5952 Hz) is another rate.
  const Rpc3File off = drive_with_delta_t("4.887700E-03");
  EXPECT_FALSE(signal::same_rate(off.history, 204.8));
  // A file of ours at 204.8 Hz carries the time step exactly, and so its rate.
  const Rpc3File ours = read_rpc3_from_memory(encode_rpc3(test::test_history(1, 10, 204.8), {}), "ours.drv");
  EXPECT_EQ(ours.header.get("DELTA_T"), "4.8828125E-03");
  EXPECT_EQ(ours.history.sample_rate(), 204.8);
  EXPECT_TRUE(signal::same_rate(ours.history, 204.8));
  EXPECT_FALSE(signal::same_rate(ours.history, 204.8 * (1 + 1e-7)));
}

TEST(Rpc3DeltaT, TheNcodeFilesRateIsKnownToItsSevenDigits) {
  const Rpc3File f = read_rpc3(std::string(RIGDRIVE_TEST_DATA_DIR) + "/rpc3/ncode-5ch-250hz.rsp");
  EXPECT_EQ(f.header.get("DELTA_T"), "4.000000E-03");
  EXPECT_NEAR(f.history.rate_precision(), 0.5e-9 / 4e-3, 1e-12);
  EXPECT_TRUE(signal::same_rate(f.history, 250.0));
  EXPECT_FALSE(signal::same_rate(f.history, 250.0 * 1.001));
}

TEST(Rpc3DeltaT, AFileReadAtSevenDigitsIsWrittenBackAtSevenDigits) {
  const Rpc3File f = drive_with_delta_t("4.882813E-03");
  const Rpc3File back = read_rpc3_from_memory(encode_rpc3(f.history, options_like(f)), "back.drv");
  EXPECT_EQ(back.header.get("DELTA_T"), "4.882813E-03");
  EXPECT_EQ(back.history.sample_rate(), f.history.sample_rate());
  EXPECT_EQ(detail::delta_t_text(204.8), "4.8828125E-03");
  EXPECT_EQ(detail::delta_t_text(250.0), "4.000000E-03");
  // 1/3000 s has no short decimal: the text reads back to the very rate.
  EXPECT_EQ(1.0 / *detail::parse_double(detail::delta_t_text(3000.0)), 3000.0);
}

}  // namespace rigdrive::io
