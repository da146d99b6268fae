#pragma once
// A whole record through a can::PlaybackSession, for the tests of the host's side of a tick on a
// simulated rig (tests/sim) and on vcan (tests/vm): the daemon plays through its playback engine,
// so only tests need this.

#include "rigdrive/can/playback_session.hpp"
#include "rigdrive/signal/time_history.hpp"

#include <cmath>
#include <cstdint>
#include <limits>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

namespace rigdrive::test {

// A whole record through a session (not RT: allocates its result). Arms, plays every sample of
// `drive` (samples x actuators, in m; converted to counts with scale_m and rounded) with ENABLE,
// and returns what came back. Stops early on a bus_down fault. `response_info` names the
// response channels (empty: "RSP1".. with unit "").
struct PlaybackResult {
  signal::TimeHistory response;       // samples x response channels, NaN where lost
  signal::TimeHistory feedback;       // samples x actuators [m], NaN where lost
  std::vector<std::uint8_t> tick_complete;
  can::SessionCounters counters;
  can::FaultRecord fault;
};

inline PlaybackResult play_record(can::PlaybackSession& session, const signal::TimeHistory& drive, double scale_m,
                                  const std::vector<signal::ChannelInfo>& response_info = {}) {
  using namespace can;
  const SessionConfig& c = session.config();
  if (drive.channels() != c.actuators) {
    throw std::invalid_argument("play_record: the drive has " + std::to_string(drive.channels()) +
                                " channels, the session " + std::to_string(c.actuators) + " actuators");
  }
  if (!(scale_m > 0)) throw std::invalid_argument("play_record: scale_m must be positive");
  std::vector<signal::ChannelInfo> info = response_info;
  if (info.empty()) info = signal::numbered_channels(c.response_channels, "", "RSP");
  if (static_cast<int>(info.size()) != c.response_channels) {
    throw std::invalid_argument("play_record: " + std::to_string(info.size()) + " response names for " +
                                std::to_string(c.response_channels) + " channels");
  }
  // Convert the whole drive to counts before arming, refusing values that do not fit.
  const Eigen::Index n = drive.samples();
  std::vector<std::int32_t> counts(static_cast<std::size_t>(n * c.actuators));
  for (Eigen::Index t = 0; t < n; ++t) {
    for (int a = 0; a < c.actuators; ++a) {
      const double v = std::round(drive(t, a) / scale_m);
      if (!std::isfinite(v) || v > std::numeric_limits<std::int32_t>::max() ||
          v < std::numeric_limits<std::int32_t>::min()) {
        throw std::invalid_argument("play_record: drive sample " + std::to_string(t) + " of channel " +
                                    std::to_string(a + 1) + " does not fit a 32-bit count");
      }
      counts[static_cast<std::size_t>(t * c.actuators + a)] = static_cast<std::int32_t>(v);
    }
  }
  PlaybackResult result;
  result.response = signal::TimeHistory(info, c.sample_rate_hz, n);
  result.feedback = signal::TimeHistory(signal::numbered_channels(c.actuators, "m", "FB"), c.sample_rate_hz, n);
  result.tick_complete.assign(static_cast<std::size_t>(n), 0);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  session.arm();
  for (Eigen::Index t = 0; t < n; ++t) {
    const std::span<const std::int32_t> setpoints(counts.data() + t * c.actuators, static_cast<std::size_t>(c.actuators));
    const TickSample& s = session.run_tick(setpoints, command_flags::enable);
    for (int a = 0; a < c.actuators; ++a) {
      result.feedback(t, a) = s.feedback_received[a] ? s.positions_counts[a] * scale_m : nan;
    }
    for (int j = 0; j < c.response_channels; ++j) {
      result.response(t, j) = s.response_received[j] ? static_cast<double>(s.responses[j]) : nan;
    }
    result.tick_complete[static_cast<std::size_t>(t)] = s.complete ? 1 : 0;
    if (session.fault().kind == SessionFault::bus_down) break;
  }
  result.counters = session.counters();
  result.fault = session.fault();
  return result;
}

}  // namespace rigdrive::test
