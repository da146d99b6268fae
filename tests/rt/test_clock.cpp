// The wall-time texts: the file-name stamp and the ISO 8601 text name the same UTC second, in
// their two spellings (a leap day, so the calendar is the C library's and not a sum of days).
#include "rigdrive/rt/clock.hpp"

#include <gtest/gtest.h>

using namespace rigdrive;

TEST(UtcTexts, TheStampAndTheIsoTextSayTheSameSecond) {
  const std::time_t leap_day_noon_less_1s = 951825599;  // 2000-02-29 11:59:59 UTC
  EXPECT_EQ(rt::utc_stamp(leap_day_noon_less_1s), "20000229T115959Z");
  EXPECT_EQ(rt::utc_iso8601(leap_day_noon_less_1s), "2000-02-29T11:59:59Z");
  EXPECT_EQ(rt::utc_stamp(0), "19700101T000000Z");
  EXPECT_EQ(rt::utc_iso8601(0), "1970-01-01T00:00:00Z");
}
