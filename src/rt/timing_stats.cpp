#include "rigdrive/rt/timing_stats.hpp"

namespace rigdrive::rt {

TimingSummary TimingStats::summary() const noexcept {
  TimingSummary s;
  s.ticks = ticks();
  s.overruns = overruns();
  s.skipped_periods = skipped_periods();
  s.latency_max_us = static_cast<double>(max_latency_ns_.load(std::memory_order_relaxed)) / 1000.0;
  std::uint64_t total = 0;
  for (int b = 0; b < bins; ++b) total += bin_count(b);
  if (total == 0) return s;
  const double wanted[3] = {0.50, 0.99, 0.999};
  double* out[3] = {&s.latency_p50_us, &s.latency_p99_us, &s.latency_p999_us};
  int next = 0;
  std::uint64_t seen = 0;
  for (int b = 0; b < bins && next < 3; ++b) {
    seen += bin_count(b);
    while (next < 3 && static_cast<double>(seen) >= wanted[next] * static_cast<double>(total)) {
      // Upper edge of the bin, but never above the maximum actually seen.
      const double edge = static_cast<double>(b + 1);
      *out[next] = edge < s.latency_max_us || b == bins - 1 ? edge : s.latency_max_us;
      ++next;
    }
  }
  return s;
}

}  // namespace rigdrive::rt
