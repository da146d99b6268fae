// The one rule for comparing rates: a rate known to the digits of a file's text matches the rig's
// within that precision and nowhere further; refusals print both rates so that they differ.
#include "rigdrive/signal/sample_rate.hpp"

#include <gtest/gtest.h>

#include <stdexcept>

using namespace rigdrive::signal;

namespace {

// A history at 1 / dt as a 7-digit DELTA_T gives it: known to half a unit in the 7th digit.
TimeHistory at_seven_digits(double dt) {
  TimeHistory h(numbered_channels(1, "m"), 1.0 / dt, 4);
  h.set_rate_precision(0.5e-9 / dt);  // dt ~ 4.9e-3: the 7th significant digit is 1e-9 s
  return h;
}

}  // namespace

TEST(SampleRate, RatesKnownExactlyMatchOnlyToRoundoff) {
  const TimeHistory h(numbered_channels(1), 204.8, 4);
  EXPECT_TRUE(same_rate(h, 204.8));
  EXPECT_TRUE(same_rate(h, 204.8 * (1 + 1e-10)));
  EXPECT_FALSE(same_rate(h, 204.8 * (1 + 1e-7)));  // what a 7-digit file may be off, not a computed rate
}

TEST(SampleRate, SevenDigitDeltaTMatchesTheRigBothRoundingsAndNotATenthOfAPercentOff) {
  // 1/204.8 s = 4.8828125E-03 exactly; MTS and nCode write 7 digits, rounding either way.
  EXPECT_TRUE(same_rate(at_seven_digits(4.882812e-3), 204.8));
  EXPECT_TRUE(same_rate(at_seven_digits(4.882813e-3), 204.8));
  // One unit further in the 7th digit is another rate.
  EXPECT_FALSE(same_rate(at_seven_digits(4.882811e-3), 204.8));
  EXPECT_FALSE(same_rate(at_seven_digits(4.882814e-3), 204.8));
  // 0.1 % off: 204.5952 Hz, DELTA_T 4.887700E-03.
  EXPECT_FALSE(same_rate(at_seven_digits(4.887700e-3), 204.8));
  // Two files at 7 digits of the same rate, one rounded down and one up, are one rate.
  EXPECT_TRUE(same_rate(at_seven_digits(4.882812e-3), at_seven_digits(4.882813e-3)));
  EXPECT_FALSE(same_rate(at_seven_digits(4.882812e-3), at_seven_digits(4.887700e-3)));
}

TEST(SampleRate, TakingTheRigsRateMakesItExact) {
  TimeHistory h = at_seven_digits(4.882813e-3);
  ASSERT_NE(h.sample_rate(), 204.8);
  take_rate(h, 204.8, "drive.drv", "the rig's rate");
  EXPECT_EQ(h.sample_rate(), 204.8);
  EXPECT_EQ(h.rate_precision(), 0.0);
  // Segments and channel picks keep what the rate is known to.
  const TimeHistory file = at_seven_digits(4.882812e-3);
  EXPECT_EQ(file.segment(1, 2).rate_precision(), file.rate_precision());
  EXPECT_EQ(file.select_channels({0}).rate_precision(), file.rate_precision());
}

TEST(SampleRate, ARefusalPrintsBothRatesSoThatTheyDiffer) {
  TimeHistory off = at_seven_digits(4.887700e-3);
  try {
    take_rate(off, 204.8, "drive.drv", "the rig's rate");
    FAIL() << "0.1 % off must be refused";
  } catch (const std::invalid_argument& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("drive.drv runs at 204.595 Hz"), std::string::npos) << m;
    EXPECT_NE(m.find("against the rig's rate 204.8 Hz"), std::string::npos) << m;
    EXPECT_NE(m.find("DELTA_T"), std::string::npos) << m;
  }
  // Rates that agree to 6 digits get the digits that tell them apart.
  const auto [a, b] = texts_apart(204.8 * (1 + 5e-7), 204.8);
  EXPECT_NE(a, b);
  EXPECT_EQ(a, "204.8001");
  EXPECT_EQ(b, "204.8");
  // Equal numbers print once, exactly.
  EXPECT_EQ(texts_apart(0.1, 0.1).first, "0.1");
  EXPECT_EQ(texts_apart(1.0 / 3.0, 1.0 / 3.0).first, "0.3333333333333333");
}

TEST(SampleRate, PrecisionOutsideItsRangeIsRefused) {
  TimeHistory h(numbered_channels(1), 100.0, 1);
  EXPECT_THROW(h.set_rate_precision(-1e-3), std::invalid_argument);
  EXPECT_THROW(h.set_rate_precision(1.0), std::invalid_argument);
  EXPECT_THROW(h.set_sample_rate(0.0), std::invalid_argument);
}
