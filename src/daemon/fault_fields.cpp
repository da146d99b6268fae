#include "rigdrive/daemon/fault_fields.hpp"

#include "rigdrive/link/control_messages.hpp"

#include <charconv>
#include <sstream>

namespace rigdrive::daemon {

namespace {

std::string response_name(const rig::RigConfig& rig, int channel_1based) {
  if (channel_1based >= 1 && channel_1based <= static_cast<int>(rig.responses.size())) {
    return rig.responses[static_cast<std::size_t>(channel_1based - 1)].name;
  }
  return std::to_string(channel_1based);
}

std::string actuator_name(const rig::RigConfig& rig, int node) {
  for (const rig::ActuatorConfig& a : rig.actuators) {
    if (a.node == node) return a.name;
  }
  return {};
}

// A response arrives as float32: its shortest float text, not the double's 17 digits.
std::string response_text(double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, static_cast<float>(v));
  return std::string(buf, r.ptr);
}

}  // namespace

std::string last_fault_fields(const EngineStatus& s, const rig::RigConfig& rig) {
  const FaultCause cause = s.last_fault.load(std::memory_order_acquire);
  std::ostringstream out;
  out << " last_fault=" << to_string(cause);
  if (cause == FaultCause::none) return out.str();
  out << " last_fault_tick=" << s.last_fault_tick.load();
  const int node = s.last_fault_node.load();
  if (node != 0) {
    out << " last_fault_node=" << node;
    const std::string name = actuator_name(rig, node);
    if (!name.empty()) out << " last_fault_actuator=" << name;
  }
  const int channel = s.last_fault_channel.load();
  if (channel != 0) {
    out << " last_fault_channel=" << response_name(rig, channel);
    if (channel <= static_cast<int>(rig.responses.size())) {
      const std::string& unit = rig.responses[static_cast<std::size_t>(channel - 1)].unit;
      if (!unit.empty() && unit.find(' ') == std::string::npos) out << " last_fault_unit=" << unit;
    }
  }
  const std::int64_t sample = s.last_fault_drive_index.load();
  if (sample >= 0) out << " last_fault_sample=" << sample;
  const double value = s.last_fault_value.load();
  const double limit = s.last_fault_limit.load();
  if (value != 0.0 || limit != 0.0) {
    out << " last_fault_value=" << (cause == FaultCause::response_abort ? response_text(value) : link::exact_text(value))
        << " last_fault_limit=" << link::exact_text(limit);
  }
  return out.str();
}

std::string warning_line(const ResponseWarning& w, const rig::RigConfig& rig) {
  std::ostringstream out;
  const rig::ResponseChannelConfig* ch =
      w.channel >= 0 && w.channel < static_cast<int>(rig.responses.size()) ? &rig.responses[static_cast<std::size_t>(w.channel)] : nullptr;
  out << "warning channel=" << (ch != nullptr ? ch->name : std::to_string(w.channel + 1));
  if (ch != nullptr && !ch->unit.empty() && ch->unit.find(' ') == std::string::npos) out << " unit=" << ch->unit;
  out << " tick=" << w.tick;
  if (w.drive_index >= 0) {
    out << " sample=" << w.drive_index << " second=" << link::exact_text(static_cast<double>(w.drive_index) / rig.sample_rate_hz);
  }
  out << " value=" << response_text(w.value);
  if (ch != nullptr) out << " level=" << link::exact_text(ch->warning_level);
  return out.str();
}

}  // namespace rigdrive::daemon
