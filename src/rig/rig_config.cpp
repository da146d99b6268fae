#include "rigdrive/rig/rig_config.hpp"

#include "rigdrive/can/protocol.hpp"

#include <cmath>
#include <set>
#include <sstream>
#include <stdexcept>

namespace rigdrive::rig {

int RigConfig::ramp_ticks(double seconds) const {
  const double ticks = std::ceil(seconds * sample_rate_hz - 1e-9);
  if (!(ticks < 2147483647.0)) {
    throw std::invalid_argument("rig configuration: a ramp of " + std::to_string(seconds) + " s at " +
                                std::to_string(sample_rate_hz) + " Hz has more ticks than an int holds");
  }
  return ticks < 1.0 ? 1 : static_cast<int>(ticks);
}

namespace {
void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("rig configuration: " + what);
}
bool positive(double v) { return std::isfinite(v) && v > 0.0; }
}  // namespace

void validate(const RigConfig& c) {
  require(positive(c.sample_rate_hz), "sample_rate_hz must be a positive number");
  require(positive(c.bit_rate), "bit_rate must be a positive number");
  require(!c.actuators.empty(), "at least one actuator is needed");
  require(c.actuators.size() <= can::max_actuators, "at most 32 actuators (PROTOCOL.md)");
  require(c.responses.size() <= can::max_response_channels, "at most 64 response channels (PROTOCOL.md)");
  namespace b = config_bounds;
  const auto within = [](double v, double lo, double hi) { return std::isfinite(v) && v >= lo && v <= hi; };
  const auto s = [](double v) {
    std::ostringstream o;
    o << v;
    return o.str();
  };
  require(within(c.sample_rate_hz, b::min_sample_rate_hz, b::max_sample_rate_hz),
          "playback.sample_rate_hz must be " + s(b::min_sample_rate_hz) + " .. " + s(b::max_sample_rate_hz) + " Hz");
  require(c.bit_rate <= b::max_bit_rate, "can.bit_rate must be at most 8e6 bit/s");
  // A ramp is at least a few periods (shorter is a step to hold) and at most minutes.
  const double min_ramp_s = b::min_ramp_periods / c.sample_rate_hz;
  const std::string ramp_range = s(min_ramp_s) + " s (" + std::to_string(b::min_ramp_periods) +
                                 " sample periods) .. " + s(b::max_ramp_s) + " s";
  require(c.ramp_in_s == 0.0 || within(c.ramp_in_s, min_ramp_s, b::max_ramp_s),
          "playback.ramp_in_s must be 0 or " + ramp_range + ", is " + s(c.ramp_in_s));
  require(within(c.ramp_out_s, min_ramp_s, b::max_ramp_s),
          "playback.ramp_out_s must be " + ramp_range + ", is " + s(c.ramp_out_s) + " (a stop or fault must never step)");
  require(within(c.max_drive_s, b::min_drive_s, b::max_drive_s),
          "playback.max_drive_s must be " + s(b::min_drive_s) + " .. " + s(b::max_drive_s) + " s");
  require(c.max_consecutive_lost >= 1, "max_consecutive_lost must be >= 1");
  require(positive(c.heartbeat_timeout_s) && c.heartbeat_timeout_s <= b::max_timeout_s,
          "playback.heartbeat_timeout_s must be > 0 and at most 60 s");
  require(positive(c.lockstep_timeout_s) && c.lockstep_timeout_s <= b::max_timeout_s,
          "playback.lockstep_timeout_s must be > 0 and at most 60 s");
  require(c.rt_priority >= 1 && c.rt_priority <= 99, "rt_priority must be 1..99");
  require(positive(c.watchdog_stall_s) && c.watchdog_stall_s <= b::max_timeout_s,
          "rt.watchdog_stall_s must be > 0 and at most 60 s");
  require(positive(c.recording_flush_s) && c.recording_flush_s <= b::max_flush_s,
          "recording.flush_interval_s must be > 0 and at most 3600 s");
  std::set<int> nodes;
  std::set<std::string> names;
  for (const ActuatorConfig& a : c.actuators) {
    const std::string who = "actuator \"" + a.name + "\": ";
    require(!a.name.empty(), "an actuator has no name");
    require(names.insert(a.name).second, who + "name used twice");
    require(a.node >= 1 && a.node <= can::max_actuators, who + "node must be 1..32");
    require(nodes.insert(a.node).second, who + "node " + std::to_string(a.node) + " used twice");
    require(positive(a.scale_m), who + "scale_m must be > 0");
    require(std::isfinite(a.stroke_min_m) && std::isfinite(a.stroke_max_m) && a.stroke_min_m < a.stroke_max_m,
            who + "stroke_min_m must be below stroke_max_m");
    require(a.hold_position_m >= a.stroke_min_m && a.hold_position_m <= a.stroke_max_m,
            who + "hold_position_m must lie inside the stroke");
    require(positive(a.max_velocity_m_s), who + "max_velocity_m_s must be > 0");
    require(positive(a.max_acceleration_m_s2), who + "max_acceleration_m_s2 must be > 0");
    // The i32 counts must hold the whole stroke.
    const double max_counts = std::max(std::fabs(a.stroke_min_m), std::fabs(a.stroke_max_m)) / a.scale_m;
    require(max_counts < 2147483647.0, who + "stroke / scale_m overflows the 32-bit setpoint");
  }
  std::set<int> channels;
  for (const ResponseChannelConfig& r : c.responses) {
    const std::string who = "response \"" + r.name + "\": ";
    require(!r.name.empty(), "a response channel has no name");
    require(names.insert(r.name).second, who + "name used twice (actuator and response names share one space)");
    require(r.channel >= 1 && r.channel <= can::max_response_channels, who + "channel must be 1..64");
    require(channels.insert(r.channel).second, who + "channel " + std::to_string(r.channel) + " used twice");
    require(std::isfinite(r.warning_level) && r.warning_level >= 0.0, who + "warning_level must be >= 0 (0: none)");
    require(std::isfinite(r.abort_level) && r.abort_level >= 0.0, who + "abort_level must be >= 0 (0: none)");
    require(r.warning_level == 0.0 || r.abort_level == 0.0 || r.abort_level > r.warning_level,
            who + "abort_level must be above warning_level");
    require(r.warning_count >= 1 && r.warning_count <= b::max_level_count, who + "warning_count must be 1..100000");
    require(r.abort_count >= 1 && r.abort_count <= b::max_level_count, who + "abort_count must be 1..100000");
  }
}

}  // namespace rigdrive::rig
