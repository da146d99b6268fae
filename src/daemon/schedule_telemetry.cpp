#include "rigdrive/daemon/schedule_telemetry.hpp"

namespace rigdrive::daemon {

rigdrive_lcm::schedule_t to_message(const ScheduleSnapshot& s, std::int64_t utime_us) {
  rigdrive_lcm::schedule_t m;
  m.utime = utime_us;
  m.state = s.state;
  m.schedule = s.schedule;
  m.plays = s.plays;
  m.plays_done = s.plays_done;
  m.play = s.play;
  m.entry = s.entry;
  m.cycle = s.cycle;
  m.repeat = s.repeat;
  m.sample = s.sample;
  m.elapsed_s = s.elapsed_s;
  m.remaining_s = s.remaining_s;
  m.drift_max = s.drift_max;
  m.warnings = s.warnings;
  m.end_reason = s.end_reason;
  return m;
}

}  // namespace rigdrive::daemon
