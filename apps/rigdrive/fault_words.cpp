#include "fault_words.hpp"

#include "rigdrive/link/control_protocol.hpp"

#include <cstdio>
#include <cstdlib>

namespace rigdrive::cli {

std::string field(const Fields& f, const std::string& key) {
  for (const auto& [k, v] : f) {
    if (k == key) return v;
  }
  return {};
}

namespace {

std::string cause_words(const std::string& cause) {
  if (cause == "lost_samples") return "too many samples in a row were lost on the bus";
  if (cause == "heartbeat_lost") return "a node's heartbeat was lost";
  if (cause == "emcy") return "a node reported an emergency (EMCY)";
  if (cause == "bus_down") return "the CAN interface went down";
  if (cause == "bus_off") return "the CAN controller went bus-off";
  if (cause == "feedback_stroke") return "an actuator's measured position left its stroke";
  if (cause == "node_fault_status") return "a node reported FAULT or INTERLOCK";
  if (cause == "following_error") return "an actuator did not follow its command (following error)";
  if (cause == "estop") return "an emergency stop was requested";
  if (cause == "response_abort") return "a response went beyond its abort level";
  return "a fault (" + cause + ")";
}

// " at drive sample 500 (2.44 s)", or "" without a sample.
std::string at_sample(const std::string& sample, double rate_hz) {
  if (sample.empty()) return {};
  std::string s = " at drive sample " + sample;
  if (rate_hz > 0) {
    char t[48];
    std::snprintf(t, sizeof t, " (%.2f s)", std::atof(sample.c_str()) / rate_hz);
    s += t;
  }
  return s;
}

// A measured value for people: four significant digits (the key=value line keeps them all).
std::string value_words(const std::string& text, const std::string& unit) {
  if (text.empty()) return "?";
  char v[48];
  std::snprintf(v, sizeof v, "%.4g", std::atof(text.c_str()));
  return std::string(v) + (unit.empty() ? "" : " " + unit);
}

}  // namespace

std::string fault_words(const Fields& f, double rate_hz) {
  const std::string cause = field(f, "last_fault");
  const std::string channel = field(f, "last_fault_channel");
  if (cause == "response_abort" && !channel.empty()) {
    const std::string unit = field(f, "last_fault_unit");
    return "the response " + channel + " reached " + value_words(field(f, "last_fault_value"), unit) +
           at_sample(field(f, "last_fault_sample"), rate_hz) + ", beyond its abort level of " +
           value_words(field(f, "last_fault_limit"), unit);
  }
  std::string s = cause_words(cause);
  const std::string actuator = field(f, "last_fault_actuator");
  if (!actuator.empty()) s += " (actuator " + actuator + ")";
  return s;
}

std::string warning_words(const std::string& line) {
  const Fields f = link::parse_fields(line);
  const std::string unit = field(f, "unit");
  std::string s = field(f, "channel") + " reached " + value_words(field(f, "value"), unit);
  const std::string sample = field(f, "sample");
  if (!sample.empty()) {
    s += " at drive sample " + sample;
    const std::string second = field(f, "second");
    if (!second.empty()) {
      char t[48];
      std::snprintf(t, sizeof t, " (%.2f s)", std::atof(second.c_str()));
      s += t;
    }
  } else {
    s += " in a ramp (tick " + field(f, "tick") + ")";
  }
  return s + ", beyond its warning level of " + value_words(field(f, "level"), unit);
}

}  // namespace rigdrive::cli
