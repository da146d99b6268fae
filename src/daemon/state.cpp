#include "rigdrive/daemon/state.hpp"

namespace rigdrive::daemon {

std::string_view to_string(PlaybackEvent e) noexcept {
  switch (e) {
    case PlaybackEvent::arm: return "arm";
    case PlaybackEvent::disarm: return "disarm";
    case PlaybackEvent::start: return "start";
    case PlaybackEvent::ramp_done: return "ramp_done";
    case PlaybackEvent::drive_end: return "drive_end";
    case PlaybackEvent::stop: return "stop";
    case PlaybackEvent::fault: return "fault";
    case PlaybackEvent::estop: return "estop";
    case PlaybackEvent::reset: return "reset";
  }
  return "?";
}

std::optional<PlaybackState> parse_playback_state(std::string_view name) noexcept {
  for (const StateRules& r : state_rules) {
    if (r.name == name) return r.state;
  }
  return std::nullopt;
}

}  // namespace rigdrive::daemon
