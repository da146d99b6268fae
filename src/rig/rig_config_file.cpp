#include "rigdrive/rig/rig_config_file.hpp"

#include "../config/section.hpp"

#include <charconv>

namespace rigdrive::rig {

namespace {

using config::Section;
using config::Zero;

// Times become nanosecond clocks and tick counts: an hour is more than any of them needs.
constexpr double kMaxSeconds = 3600.0;
// Classic CAN carries a few kHz of ticks at most; a rate above this is a typo.
constexpr double kMaxRateHz = 100000.0;

void read_playback(Section& s, RigConfig& c) {
  s.positive_at_most("sample_rate_hz", kMaxRateHz, c.sample_rate_hz);
  s.positive_at_most("ramp_in_s", kMaxSeconds, c.ramp_in_s, Zero::allowed);
  s.positive_at_most("ramp_out_s", kMaxSeconds, c.ramp_out_s);
  s.positive("max_drive_s", c.max_drive_s);
  s.integer("max_consecutive_lost", 1, 1000, c.max_consecutive_lost);
  s.positive_at_most("heartbeat_timeout_s", kMaxSeconds, c.heartbeat_timeout_s);
  s.positive_at_most("lockstep_timeout_s", kMaxSeconds, c.lockstep_timeout_s);
  s.choice("pacing", {{"realtime", Pacing::realtime}, {"lockstep", Pacing::lockstep}}, c.pacing);
}

ActuatorConfig read_actuator(Section& s, std::size_t index) {
  ActuatorConfig a;
  const bool named = s.text("name", a.name);
  a.node = static_cast<std::uint8_t>(index + 1);
  s.integer("node", 1, 32, a.node);
  s.positive("scale_m", a.scale_m);
  s.number("stroke_min_m", a.stroke_min_m);
  s.number("stroke_max_m", a.stroke_max_m);
  s.positive("max_velocity_m_s", a.max_velocity_m_s);
  s.positive("max_acceleration_m_s2", a.max_acceleration_m_s2);
  s.number("hold_position_m", a.hold_position_m);
  s.positive("max_following_error_m", a.max_following_error_m, Zero::allowed);
  s.refuse_unknown();
  if (!named) s.fail("name", "every actuator needs a name");
  if (!(a.stroke_min_m < a.stroke_max_m)) s.fail("stroke_max_m", "must be above stroke_min_m");
  if (a.hold_position_m < a.stroke_min_m || a.hold_position_m > a.stroke_max_m) {
    s.fail("hold_position_m", "must lie inside the stroke");
  }
  return a;
}

// warning_level / abort_level (>= 0, 0 = none; abort above warning) and their counts of
// consecutive samples; a count without its level is refused, as it would do nothing.
void read_response_levels(Section& s, ResponseChannelConfig& ch) {
  s.positive("warning_level", ch.warning_level, Zero::allowed);
  s.positive("abort_level", ch.abort_level, Zero::allowed);
  const bool warning_counted = s.integer("warning_count", 1, config_bounds::max_level_count, ch.warning_count);
  const bool abort_counted = s.integer("abort_count", 1, config_bounds::max_level_count, ch.abort_count);
  s.refuse_unknown();
  if (ch.warning_level > 0.0 && ch.abort_level > 0.0 && !(ch.abort_level > ch.warning_level)) {
    char warning[32];
    const auto end = std::to_chars(warning, warning + sizeof warning, ch.warning_level).ptr;
    s.fail("abort_level", "must be above warning_level (" + std::string(warning, end) + ")");
  }
  if (warning_counted && ch.warning_level == 0.0) s.fail("warning_count", "has no warning_level to count for");
  if (abort_counted && ch.abort_level == 0.0) s.fail("abort_count", "has no abort_level to count for");
}

ResponseChannelConfig read_response(Section& s, std::size_t index) {
  ResponseChannelConfig ch;
  const bool named = s.text("name", ch.name);
  s.text("unit", ch.unit);
  ch.channel = static_cast<std::uint8_t>(index + 1);
  s.integer("channel", 1, 64, ch.channel);
  read_response_levels(s, ch);
  if (!named) s.fail("name", "every response channel needs a name");
  return ch;
}

RigConfig read(const config::TomlFile& file) {
  RigConfig c;
  Section::read(file, [&](Section& root) {
    root.table("can", [&](Section& s) {
      s.text("interface", c.can_interface);
      s.positive("bit_rate", c.bit_rate);
    });
    root.table("playback", [&](Section& s) { read_playback(s, c); });
    root.table("rt", [&](Section& s) {
      s.integer("priority", 1, 99, c.rt_priority);
      s.integer("cpu", -1, 1023, c.rt_cpu);
      s.positive_at_most("watchdog_stall_s", kMaxSeconds, c.watchdog_stall_s);
    });
    root.table("lcm", [&](Section& s) { s.text("url", c.lcm_url); });
    root.table("control", [&](Section& s) {
      s.text("socket", c.socket_path);
      s.text("group", c.socket_group);
    });
    root.table("recording", [&](Section& s) {
      s.text("directory", c.recording_dir);
      s.positive_at_most("flush_interval_s", kMaxSeconds, c.recording_flush_s);
    });
    root.tables("actuator", [&](Section& s, std::size_t i) { c.actuators.push_back(read_actuator(s, i)); });
    root.tables("response", [&](Section& s, std::size_t i) { c.responses.push_back(read_response(s, i)); });
    root.refuse_unknown();
    if (c.actuators.empty()) root.fail("actuator", "at least one [[actuator]] is needed");
  });
  try {
    validate(c);
  } catch (const std::invalid_argument& e) {
    throw config::ConfigFileError(file.origin + ": " + e.what());
  }
  return c;
}

}  // namespace

RigConfig parse_rig_config(const std::string& toml_text, const std::string& origin) {
  return read(config::parse_toml_text(toml_text, origin));
}

RigConfig load_rig_config(const std::string& path) { return read(config::load_toml_file(path)); }

}  // namespace rigdrive::rig
