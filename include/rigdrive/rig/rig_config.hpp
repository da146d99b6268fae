#pragma once
// The rig as the daemon drives it: CAN interface, sample rate, actuators with their limits and
// hold positions, response channels, ramp times, loss policy, and where telemetry and the control
// socket live. Read from config/rigdrive.toml by rig/rig_config_file.hpp; plain values here so the
// RT loop and the checks need no parser. Its own part (rig), below the daemon, the limits and the
// campaign, which all describe the same rig with it.

#include "rigdrive/can/pacing.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace rigdrive::rig {

struct ActuatorConfig {
  std::string name;             // drive channel of this actuator, e.g. "LF_Z"
  std::uint8_t node = 1;        // CAN node 1..32
  double scale_m = 1e-6;        // metres per count (PROTOCOL.md default: 1 um)
  double stroke_min_m = -0.1;   // command and feedback must stay inside [min, max]
  double stroke_max_m = 0.1;
  double max_velocity_m_s = 1.0;        // |d drive / dt| limit
  double max_acceleration_m_s2 = 100.0; // |d2 drive / dt2| limit
  double hold_position_m = 0.0;         // where ARMED holds and every ramp ends
  // Feedback farther than this from the command of the tick before is a fault (a following error
  // limit); <= 0 turns the check off and leaves only the stroke check on feedback.
  double max_following_error_m = 0.0;
};

struct ResponseChannelConfig {
  std::string name;          // e.g. "LF_SPINDLE_Z"
  std::string unit;          // e.g. "m/s^2"
  std::uint8_t channel = 1;  // CAN response channel 1..64
  // Response limits, as rig software has them (abort envelopes, alarm/abort levels): |response|
  // in the channel's unit beyond warning_level for warning_count samples in a row is a warning
  // (published, listed in the play's result, the play goes on); beyond abort_level for
  // abort_count samples in a row is a fault that ramps out. 0 = no such level. A count of 1 lets
  // no sample beyond through; a larger one rides out single-sample spikes (noise, glitches).
  double warning_level = 0.0;
  double abort_level = 0.0;
  int warning_count = 1;
  int abort_count = 1;
};

using Pacing = can::Pacing;

struct RigConfig {
  std::string can_interface = "vcan0";
  double bit_rate = 1e6;           // bit/s, for the bus-load check
  double sample_rate_hz = 204.8;
  std::vector<ActuatorConfig> actuators;
  std::vector<ResponseChannelConfig> responses;
  double ramp_in_s = 1.0;          // hold -> first drive sample (0, or 4 periods .. 600 s)
  double ramp_out_s = 1.0;         // last command -> hold, also on every fault (4 periods .. 600 s)
  double max_drive_s = 14400.0;    // longest drive the daemon takes (1 s .. 24 h): caps `play` size
  int max_consecutive_lost = 3;    // PROTOCOL.md default: the third lost sample in a row is a fault
  double heartbeat_timeout_s = 0.3;
  Pacing pacing = Pacing::realtime;
  double lockstep_timeout_s = 0.5;
  std::string lcm_url = "udpm://239.255.76.67:7667?ttl=0";
  std::string socket_path = "/run/rigdrive/control.sock";
  std::string socket_group = "rigdrive";
  int rt_priority = 80;            // SCHED_FIFO priority of the RT loop, 1..99
  int rt_cpu = -1;                 // CPU to pin the RT loop to, -1 = no pinning
  double watchdog_stall_s = 0.5;   // the loop counts as stalled when no tick for this long
  // Every playback's full record (responses, commands, feedback, ramps included) is streamed to
  // <recording_dir>/play-<UTC time>-<n>.rsp as it plays (PATH.partial until it ends), flushed
  // every recording_flush_s. "" records in memory only (tests; nothing survives a crash).
  std::string recording_dir = "/var/lib/rigdrive/recordings";
  double recording_flush_s = 1.0;

  double period_s() const { return 1.0 / sample_rate_hz; }
  // Ticks of a ramp of `seconds`, at least 1. Throws std::invalid_argument when the count does
  // not fit an int (validate() bounds the configured ramps far below that).
  int ramp_ticks(double seconds) const;
};

// Checks the configuration as a whole (node numbers unique and in range, limits ordered, hold
// inside the stroke, rate positive, ...) and bounds every duration and rate to what a rig can mean
// (config_bounds below), so the arithmetic on them (ticks, samples, bytes) cannot overflow.
// Throws std::invalid_argument naming the actuator or channel and the field.
void validate(const RigConfig& config);

// The bounds validate() enforces.
namespace config_bounds {
inline constexpr double min_sample_rate_hz = 1.0;
inline constexpr double max_sample_rate_hz = 20000.0;
inline constexpr int min_ramp_periods = 4;      // a ramp shorter than this is a step
inline constexpr double max_ramp_s = 600.0;     // ten minutes
inline constexpr double min_drive_s = 1.0;
inline constexpr double max_drive_s = 86400.0;  // a day
inline constexpr double max_timeout_s = 60.0;   // heartbeat, lockstep, watchdog stall
inline constexpr double max_flush_s = 3600.0;
inline constexpr double max_bit_rate = 8e6;     // CAN FD's data phase
inline constexpr int max_level_count = 100000;  // consecutive samples for a response level
}  // namespace config_bounds

}  // namespace rigdrive::rig
