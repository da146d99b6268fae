#include "rigdrive/rt/clock.hpp"

#include <time.h>

namespace rigdrive::rt {

std::chrono::nanoseconds monotonic_now() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return std::chrono::seconds(ts.tv_sec) + std::chrono::nanoseconds(ts.tv_nsec);
}

namespace {

std::string utc_text(std::time_t t, const char* format) {
  std::tm tm{};
  gmtime_r(&t, &tm);
  char text[32];
  std::strftime(text, sizeof text, format, &tm);
  return text;
}

}  // namespace

std::string utc_stamp(std::time_t t) { return utc_text(t, "%Y%m%dT%H%M%SZ"); }

std::string utc_iso8601(std::time_t t) { return utc_text(t, "%Y-%m-%dT%H:%M:%SZ"); }

}  // namespace rigdrive::rt
