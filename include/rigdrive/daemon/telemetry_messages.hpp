#pragma once
// The daemon's records as LCM messages (lcmtypes/*.lcm, generated rigdrive_lcm:: types), and the
// encoding to the bytes that telemetry::Publisher sends. Non-RT: these allocate.

#include "rigdrive/daemon/playback_engine.hpp"
#include "rigdrive/rt/timing_stats.hpp"

#include <rigdrive_lcm/fault_t.hpp>
#include <rigdrive_lcm/sample_t.hpp>
#include <rigdrive_lcm/status_t.hpp>
#include <rigdrive_lcm/warning_t.hpp>

#include <cstdint>
#include <vector>

namespace rigdrive::daemon {

rigdrive_lcm::sample_t to_message(const TickRecord& r);
rigdrive_lcm::fault_t to_message(const FaultEvent& e, std::int64_t utime_us);
// The response warnings a tick marks (TickRecord::response_warning), one message per channel.
std::vector<rigdrive_lcm::warning_t> warnings_of(const TickRecord& r, const rig::RigConfig& rig);

struct StatusInputs {
  const EngineStatus* engine = nullptr;
  rt::TimingSummary timing;
  std::uint64_t handoff_overflows = 0;
  bool sched_fifo = false;
  bool memory_locked = false;
};
rigdrive_lcm::status_t to_message(const StatusInputs& s, std::int64_t utime_us);

// Encodes any generated LCM type to its wire bytes.
template <typename Message>
std::vector<std::uint8_t> encode_lcm(const Message& m) {
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(m.getEncodedSize()));
  m.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
  return bytes;
}

std::int64_t wall_utime_us();

}  // namespace rigdrive::daemon
