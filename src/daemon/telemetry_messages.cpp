#include "rigdrive/daemon/telemetry_messages.hpp"

#include <time.h>

namespace rigdrive::daemon {

std::int64_t wall_utime_us() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000 + ts.tv_nsec / 1000;
}

rigdrive_lcm::sample_t to_message(const TickRecord& r) {
  rigdrive_lcm::sample_t m;
  m.utime = r.utime_us;
  m.tick = static_cast<std::int32_t>(r.tick);
  m.state = static_cast<std::int8_t>(r.state);
  m.drive_index = r.drive_index;
  m.complete = r.complete;
  m.command_flags = static_cast<std::int8_t>(r.command_flags);
  m.num_actuators = static_cast<std::int8_t>(r.actuators);
  m.command_m.assign(r.command_m, r.command_m + r.actuators);
  m.feedback_m.assign(r.feedback_m, r.feedback_m + r.actuators);
  m.feedback_status.resize(r.actuators);
  for (int a = 0; a < r.actuators; ++a) m.feedback_status[static_cast<std::size_t>(a)] = static_cast<std::int8_t>(r.feedback_status[a]);
  m.feedback_received = static_cast<std::int32_t>(r.feedback_received);
  m.num_responses = static_cast<std::int8_t>(r.responses);
  m.response.assign(r.response, r.response + r.responses);
  m.response_status.resize(r.responses);
  for (int j = 0; j < r.responses; ++j) m.response_status[static_cast<std::size_t>(j)] = static_cast<std::int8_t>(r.response_status[j]);
  m.response_received = static_cast<std::int64_t>(r.response_received);
  return m;
}

rigdrive_lcm::fault_t to_message(const FaultEvent& e, std::int64_t utime_us) {
  rigdrive_lcm::fault_t m;
  m.utime = utime_us;
  m.tick = static_cast<std::int32_t>(e.tick);
  m.cause = std::string(to_string(e.cause));
  m.state = std::string(to_string(e.state));
  m.node = e.node;
  m.channel = e.channel;
  m.error_code = e.code;
  m.value = e.value;
  m.limit = e.limit;
  m.description = describe(e);
  return m;
}

std::vector<rigdrive_lcm::warning_t> warnings_of(const TickRecord& r, const rig::RigConfig& rig) {
  std::vector<rigdrive_lcm::warning_t> out;
  for (int j = 0; j < r.responses && j < static_cast<int>(rig.responses.size()); ++j) {
    if ((r.response_warning & (std::uint64_t{1} << j)) == 0) continue;
    const rig::ResponseChannelConfig& ch = rig.responses[static_cast<std::size_t>(j)];
    rigdrive_lcm::warning_t m;
    m.utime = r.utime_us;
    m.tick = static_cast<std::int32_t>(r.tick);
    m.state = std::string(to_string(r.state));
    m.drive_index = r.drive_index;
    m.channel = ch.channel;
    m.name = ch.name;
    m.unit = ch.unit;
    m.value = r.response[j];
    m.level = ch.warning_level;
    m.count = ch.warning_count;
    out.push_back(std::move(m));
  }
  return out;
}

rigdrive_lcm::status_t to_message(const StatusInputs& s, std::int64_t utime_us) {
  rigdrive_lcm::status_t m;
  const EngineStatus& e = *s.engine;
  m.utime = utime_us;
  m.state = std::string(to_string(e.state.load()));
  m.tick = static_cast<std::int32_t>(e.tick.load());
  m.drive_index = e.drive_index.load();
  m.drive_samples = e.drive_samples.load();
  m.ticks = static_cast<std::int64_t>(e.ticks.load());
  m.lost_ticks = static_cast<std::int64_t>(e.lost_ticks.load());
  m.faults = static_cast<std::int64_t>(e.faults.load());
  m.last_fault = std::string(to_string(e.last_fault.load()));
  m.response_warnings = static_cast<std::int64_t>(e.response_warnings.load());
  m.overruns = static_cast<std::int64_t>(s.timing.overruns);
  m.skipped_periods = static_cast<std::int64_t>(s.timing.skipped_periods);
  m.handoff_overflows = static_cast<std::int64_t>(s.handoff_overflows);
  m.latency_p50_us = s.timing.latency_p50_us;
  m.latency_p99_us = s.timing.latency_p99_us;
  m.latency_p999_us = s.timing.latency_p999_us;
  m.latency_max_us = s.timing.latency_max_us;
  m.sched_fifo = s.sched_fifo;
  m.memory_locked = s.memory_locked;
  return m;
}

}  // namespace rigdrive::daemon
