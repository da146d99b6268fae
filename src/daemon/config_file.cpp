#include "rigdrive/daemon/config_file.hpp"

#include "rigdrive/io/atomic_file.hpp"
#include "../config/toml_reader.hpp"

#include <charconv>
#include <fstream>
#include <set>
#include <sstream>

namespace rigdrive::daemon {

namespace {

// Times become nanosecond clocks and tick counts: an hour is more than any of them needs.
constexpr double kMaxSeconds = 3600.0;
// Classic CAN carries a few kHz of ticks at most; a rate above this is a typo.
constexpr double kMaxRateHz = 100000.0;

// warning_level / abort_level (>= 0, 0 = none; abort above warning) and their counts of
// consecutive samples; a count without its level is refused, as it would do nothing.
void read_response_levels(const config::TomlReader& r, const toml::table& t, const std::string& p,
                          rig::ResponseChannelConfig& ch) {
  r.positive(t, p, "warning_level", ch.warning_level, true);
  r.positive(t, p, "abort_level", ch.abort_level, true);
  if (ch.warning_level > 0.0 && ch.abort_level > 0.0 && !(ch.abort_level > ch.warning_level)) {
    char warning[32];
    const auto end = std::to_chars(warning, warning + sizeof warning, ch.warning_level).ptr;
    r.fail(t.get("abort_level"), p + "abort_level", "must be above warning_level (" + std::string(warning, end) + ")");
  }
  r.integer(t, p, "warning_count", 1, rig::config_bounds::max_level_count, ch.warning_count);
  r.integer(t, p, "abort_count", 1, rig::config_bounds::max_level_count, ch.abort_count);
  if (t.contains("warning_count") && ch.warning_level == 0.0) {
    r.fail(t.get("warning_count"), p + "warning_count", "has no warning_level to count for");
  }
  if (t.contains("abort_count") && ch.abort_level == 0.0) {
    r.fail(t.get("abort_count"), p + "abort_count", "has no abort_level to count for");
  }
}

rig::RigConfig parse(const std::string& toml_text, const std::string& origin) {
  const toml::table root = config::parse_toml(toml_text, origin);
  const config::TomlReader r(origin);
  r.only(root, "", {"can", "playback", "rt", "lcm", "control", "recording", "actuator", "response"});
  rig::RigConfig c;
  if (const toml::table* t = r.table(root, "", "can")) {
    r.only(*t, "can.", {"interface", "bit_rate"});
    r.text(*t, "can.", "interface", c.can_interface);
    r.positive(*t, "can.", "bit_rate", c.bit_rate);
  }
  if (const toml::table* t = r.table(root, "", "playback")) {
    r.only(*t, "playback.", {"sample_rate_hz", "ramp_in_s", "ramp_out_s", "max_consecutive_lost",
                             "heartbeat_timeout_s", "pacing", "lockstep_timeout_s", "max_drive_s"});
    r.positive_at_most(*t, "playback.", "sample_rate_hz", kMaxRateHz, c.sample_rate_hz);
    r.positive_at_most(*t, "playback.", "ramp_in_s", kMaxSeconds, c.ramp_in_s, true);
    r.positive_at_most(*t, "playback.", "ramp_out_s", kMaxSeconds, c.ramp_out_s);
    r.positive(*t, "playback.", "max_drive_s", c.max_drive_s);
    long long lost = c.max_consecutive_lost;
    r.integer(*t, "playback.", "max_consecutive_lost", 1, 1000, lost);
    c.max_consecutive_lost = static_cast<int>(lost);
    r.positive_at_most(*t, "playback.", "heartbeat_timeout_s", kMaxSeconds, c.heartbeat_timeout_s);
    r.positive_at_most(*t, "playback.", "lockstep_timeout_s", kMaxSeconds, c.lockstep_timeout_s);
    std::string pacing = "realtime";
    r.text(*t, "playback.", "pacing", pacing);
    if (pacing == "realtime") {
      c.pacing = rig::Pacing::realtime;
    } else if (pacing == "lockstep") {
      c.pacing = rig::Pacing::lockstep;
    } else {
      r.fail(t->get("pacing"), "playback.pacing", "must be \"realtime\" or \"lockstep\"");
    }
  }
  if (const toml::table* t = r.table(root, "", "rt")) {
    r.only(*t, "rt.", {"priority", "cpu", "watchdog_stall_s"});
    long long v = c.rt_priority;
    r.integer(*t, "rt.", "priority", 1, 99, v);
    c.rt_priority = static_cast<int>(v);
    v = c.rt_cpu;
    r.integer(*t, "rt.", "cpu", -1, 1023, v);
    c.rt_cpu = static_cast<int>(v);
    r.positive_at_most(*t, "rt.", "watchdog_stall_s", kMaxSeconds, c.watchdog_stall_s);
  }
  if (const toml::table* t = r.table(root, "", "lcm")) {
    r.only(*t, "lcm.", {"url"});
    r.text(*t, "lcm.", "url", c.lcm_url);
  }
  if (const toml::table* t = r.table(root, "", "control")) {
    r.only(*t, "control.", {"socket", "group"});
    r.text(*t, "control.", "socket", c.socket_path);
    r.text(*t, "control.", "group", c.socket_group);
  }
  if (const toml::table* t = r.table(root, "", "recording")) {
    r.only(*t, "recording.", {"directory", "flush_interval_s"});
    r.text(*t, "recording.", "directory", c.recording_dir);
    r.positive_at_most(*t, "recording.", "flush_interval_s", kMaxSeconds, c.recording_flush_s);
  }
  const toml::node* acts = root.get("actuator");
  if (acts == nullptr) r.fail(nullptr, "actuator", "at least one [[actuator]] is needed");
  if (!acts->is_array_of_tables()) r.fail(acts, "actuator", "must be an array of tables ([[actuator]])");
  int index = 0;
  for (const toml::node& n : *acts->as_array()) {
    const toml::table& t = *n.as_table();
    const std::string p = "actuator[" + std::to_string(index++) + "].";
    r.only(t, p, {"name", "node", "scale_m", "stroke_min_m", "stroke_max_m", "max_velocity_m_s",
                  "max_acceleration_m_s2", "hold_position_m", "max_following_error_m"});
    rig::ActuatorConfig a;
    if (!t.contains("name")) r.fail(&t, p + "name", "every actuator needs a name");
    r.text(t, p, "name", a.name);
    long long node = index;
    r.integer(t, p, "node", 1, 32, node);
    a.node = static_cast<std::uint8_t>(node);
    r.positive(t, p, "scale_m", a.scale_m);
    r.number(t, p, "stroke_min_m", a.stroke_min_m);
    r.number(t, p, "stroke_max_m", a.stroke_max_m);
    if (!(a.stroke_min_m < a.stroke_max_m)) r.fail(t.get("stroke_max_m"), p + "stroke_max_m", "must be above stroke_min_m");
    r.positive(t, p, "max_velocity_m_s", a.max_velocity_m_s);
    r.positive(t, p, "max_acceleration_m_s2", a.max_acceleration_m_s2);
    r.number(t, p, "hold_position_m", a.hold_position_m);
    if (a.hold_position_m < a.stroke_min_m || a.hold_position_m > a.stroke_max_m) {
      r.fail(t.get("hold_position_m"), p + "hold_position_m", "must lie inside the stroke");
    }
    r.positive(t, p, "max_following_error_m", a.max_following_error_m, true);
    c.actuators.push_back(a);
  }
  if (const toml::node* resp = root.get("response")) {
    if (!resp->is_array_of_tables()) r.fail(resp, "response", "must be an array of tables ([[response]])");
    index = 0;
    for (const toml::node& n : *resp->as_array()) {
      const toml::table& t = *n.as_table();
      const std::string p = "response[" + std::to_string(index++) + "].";
      r.only(t, p, {"name", "unit", "channel", "warning_level", "abort_level", "warning_count", "abort_count"});
      rig::ResponseChannelConfig ch;
      if (!t.contains("name")) r.fail(&t, p + "name", "every response channel needs a name");
      r.text(t, p, "name", ch.name);
      r.text(t, p, "unit", ch.unit);
      long long channel = index;
      r.integer(t, p, "channel", 1, 64, channel);
      ch.channel = static_cast<std::uint8_t>(channel);
      read_response_levels(r, t, p, ch);
      c.responses.push_back(ch);
    }
  }
  try {
    rig::validate(c);
  } catch (const std::invalid_argument& e) {
    throw ConfigError(origin + ": " + e.what());
  }
  return c;
}

}  // namespace

rig::RigConfig parse_rig_config(const std::string& toml_text, const std::string& origin) {
  try {
    return parse(toml_text, origin);
  } catch (const config::ConfigFileError& e) {
    throw ConfigError(e.what());
  }
}

rig::RigConfig load_rig_config(const std::string& path) {
  io::require_regular_file(path);
  std::ifstream in(path);
  if (!in) throw ConfigError(path + ": cannot open the configuration file");
  std::stringstream buffer;
  buffer << in.rdbuf();
  return parse_rig_config(buffer.str(), path);
}

}  // namespace rigdrive::daemon
