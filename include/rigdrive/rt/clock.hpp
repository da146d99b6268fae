#pragma once
// The project's clocks, one of each. CLOCK_MONOTONIC since boot is what the RT loop sleeps on,
// what the buses stamp frames with and what the playback session's deadlines are measured in, so
// all of them read it here and their times compare. The UTC stamp names files by wall time
// (recordings, superseded campaign plays): sortable, and free of ':' for every file system; the
// ISO 8601 text says a wall time inside a file (a schedule summary's end of play).

#include <chrono>
#include <cstdint>
#include <ctime>
#include <string>

namespace rigdrive::rt {

std::chrono::nanoseconds monotonic_now() noexcept;
inline std::int64_t monotonic_now_ns() noexcept { return monotonic_now().count(); }

// `t` in UTC as "20261218T155900Z".
std::string utc_stamp(std::time_t t);
// `t` in UTC as "2026-12-18T15:59:00Z", as a spreadsheet reads it.
std::string utc_iso8601(std::time_t t);

}  // namespace rigdrive::rt
