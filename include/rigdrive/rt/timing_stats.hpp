#pragma once
// Timing statistics of the RT loop: a wake-up latency histogram (1 us bins up to 20 ms, one bin
// above), overruns and skipped periods. One writer (the RT thread) records with relaxed stores;
// any thread may read, and summary() computes percentiles outside the loop.
//
// RT-safe: record_wakeup(), record_overrun(). Any thread: summary(), counters.

#include <array>
#include <atomic>
#include <cstdint>

namespace rigdrive::rt {

struct TimingSummary {
  std::uint64_t ticks = 0;
  std::uint64_t overruns = 0;       // ticks whose work ended after the next deadline
  std::uint64_t skipped_periods = 0;  // periods skipped ahead after overruns
  double latency_p50_us = 0;
  double latency_p99_us = 0;
  double latency_p999_us = 0;
  double latency_max_us = 0;
};

class TimingStats {
 public:
  static constexpr int bins = 20000;  // 1 us each; the last bin holds everything above

  void record_wakeup(std::int64_t latency_ns) noexcept {
    const std::int64_t us = latency_ns < 0 ? 0 : latency_ns / 1000;
    const int bin = us >= bins - 1 ? bins - 1 : static_cast<int>(us);
    bump(histogram_[bin]);
    bump(ticks_);
    if (latency_ns > max_latency_ns_.load(std::memory_order_relaxed)) {
      max_latency_ns_.store(latency_ns, std::memory_order_relaxed);
    }
  }
  void record_overrun(std::uint64_t skipped) noexcept {
    bump(overruns_);
    skipped_.store(skipped_.load(std::memory_order_relaxed) + skipped, std::memory_order_relaxed);
  }

  std::uint64_t ticks() const noexcept { return ticks_.load(std::memory_order_relaxed); }
  std::uint64_t overruns() const noexcept { return overruns_.load(std::memory_order_relaxed); }
  std::uint64_t skipped_periods() const noexcept { return skipped_.load(std::memory_order_relaxed); }
  std::uint64_t bin_count(int bin) const noexcept { return histogram_[bin].load(std::memory_order_relaxed); }

  // Percentiles from the histogram (upper edge of the bin holding the p-th sample); not RT-safe
  // in the sense of cheap (20000 bins), call it from a non-RT thread.
  TimingSummary summary() const noexcept;

 private:
  template <typename A>
  static void bump(A& a) noexcept {
    a.store(a.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
  }
  std::array<std::atomic<std::uint64_t>, bins> histogram_{};
  std::atomic<std::uint64_t> ticks_{0};
  std::atomic<std::uint64_t> overruns_{0};
  std::atomic<std::uint64_t> skipped_{0};
  std::atomic<std::int64_t> max_latency_ns_{0};
};

}  // namespace rigdrive::rt
