// Hand-off overflow counting and the latency histogram's percentiles, against a sort of the raw
// values (the histogram rounds up to whole microseconds).
#include "rigdrive/rt/handoff.hpp"
#include "rigdrive/rt/timing_stats.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <random>
#include <vector>

using namespace rigdrive::rt;

TEST(Handoff, CountsOverflowInsteadOfWaiting) {
  Handoff<int> h(8);
  int pushed = 0;
  for (int i = 0; i < 100; ++i) pushed += h.push(i) ? 1 : 0;
  EXPECT_GE(pushed, 8);
  EXPECT_EQ(h.pushed() + h.overflows(), 100U);
  EXPECT_EQ(h.pushed(), static_cast<std::uint64_t>(pushed));
  int v = -1;
  for (int i = 0; i < pushed; ++i) {
    ASSERT_TRUE(h.pop(v));
    EXPECT_EQ(v, i) << "items come out in order";
  }
  EXPECT_FALSE(h.pop(v));
}

TEST(TimingStats, PercentilesMatchSortedValuesToTheMicrosecond) {
  auto stats = std::make_unique<TimingStats>();
  std::mt19937 rng(5);
  std::lognormal_distribution<double> dist(std::log(20000.0), 0.6);  // ns, around 20 us
  std::vector<std::int64_t> values;
  for (int i = 0; i < 100000; ++i) {
    const auto ns = static_cast<std::int64_t>(dist(rng));
    values.push_back(ns);
    stats->record_wakeup(ns);
  }
  std::sort(values.begin(), values.end());
  auto pct = [&](double p) {
    const auto idx = static_cast<std::size_t>(std::ceil(p * static_cast<double>(values.size()))) - 1;
    return static_cast<double>(values[idx]) / 1000.0;
  };
  const TimingSummary s = stats->summary();
  EXPECT_EQ(s.ticks, 100000U);
  EXPECT_NEAR(s.latency_p50_us, pct(0.5), 1.0);
  EXPECT_NEAR(s.latency_p99_us, pct(0.99), 1.0);
  EXPECT_NEAR(s.latency_p999_us, pct(0.999), 1.0);
  EXPECT_DOUBLE_EQ(s.latency_max_us, static_cast<double>(values.back()) / 1000.0);
  EXPECT_GE(s.latency_p50_us, pct(0.5)) << "bins report their upper edge";
}
