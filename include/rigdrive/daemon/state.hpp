#pragma once
// The playback state machine of the daemon: one table, here, that says what each state allows and
// which event leads where. Nothing else in the daemon changes the state; every change goes through
// PlaybackStateMachine::apply, which refuses what the table does not list.
//
//   state     nodes enabled  command sent to the actuators          accepts
//   IDLE      no             none (nodes disabled, hold flag)       arm, estop
//   ARMED     yes            the hold position                      start, disarm, fault, estop
//   RAMP_IN   yes            hold -> first drive sample (smooth)    ramp_done, stop, fault, estop
//   PLAYING   yes            the drive, sample by sample            drive_end, stop, fault, estop
//   RAMP_OUT  yes            last command -> hold (smooth)          ramp_done, fault, estop
//   FAULT     no             none; latched until reset              reset, estop
//
// A fault while moving (RAMP_IN, PLAYING) does not disable at once: it leads to RAMP_OUT with the
// fault latched, and the end of that ramp leads to FAULT, where the nodes are disabled. A fault in
// RAMP_OUT keeps ramping (the ramp is already the safe reaction) and latches, so that ramp also ends
// in FAULT. A fault in ARMED goes to FAULT directly: the command already is the hold position.
// ESTOP skips the ramp from every state: the nodes perform their own fault reaction at once.
//
// All functions are noexcept and allocate nothing: the RT loop owns the machine.

#include <array>
#include <cstdint>
#include <optional>
#include <string_view>

namespace rigdrive::daemon {

enum class PlaybackState : std::uint8_t { idle, armed, ramp_in, playing, ramp_out, fault };
inline constexpr int playback_state_count = 6;

enum class PlaybackEvent : std::uint8_t {
  arm,        // a checked drive is loaded and the nodes are enabled at hold
  disarm,     // leave ARMED without playing
  start,      // begin the ramp in
  ramp_done,  // the current ramp reached its end
  drive_end,  // the last drive sample was sent
  stop,       // operator stop or SIGTERM: ramp out, no fault
  fault,      // any detected fault (cause kept beside the machine)
  estop,      // emergency stop: no ramp
  reset,      // operator acknowledges a fault
};
inline constexpr int playback_event_count = 9;

// What the RT loop sends to the actuators in a state.
enum class CommandSource : std::uint8_t { none, hold, ramp, drive };

struct StateRules {
  PlaybackState state;
  std::string_view name;
  bool nodes_enabled;      // COMMAND frames carry ENABLE
  CommandSource command;   // where the setpoint comes from
  bool moving;             // the command may differ from hold: a fault must ramp out
  bool accepts_new_drive;  // a drive may be loaded (arm) in this state
};

inline constexpr std::array<StateRules, playback_state_count> state_rules{{
    {PlaybackState::idle, "IDLE", false, CommandSource::none, false, true},
    {PlaybackState::armed, "ARMED", true, CommandSource::hold, false, false},
    {PlaybackState::ramp_in, "RAMP_IN", true, CommandSource::ramp, true, false},
    {PlaybackState::playing, "PLAYING", true, CommandSource::drive, true, false},
    {PlaybackState::ramp_out, "RAMP_OUT", true, CommandSource::ramp, true, false},
    {PlaybackState::fault, "FAULT", false, CommandSource::none, false, false},
}};

constexpr const StateRules& rules(PlaybackState s) noexcept { return state_rules[static_cast<int>(s)]; }
constexpr std::string_view to_string(PlaybackState s) noexcept { return rules(s).name; }
std::string_view to_string(PlaybackEvent e) noexcept;
// Parses "IDLE", "ARMED", ... (as to_string writes them).
std::optional<PlaybackState> parse_playback_state(std::string_view name) noexcept;

struct Transition {
  PlaybackState from;
  PlaybackEvent event;
  PlaybackState to;
};

// Every allowed transition; anything not listed is refused. RAMP_OUT's ramp_done leads to IDLE or
// FAULT depending on whether a fault is latched: the table lists IDLE, the machine redirects.
inline constexpr std::array<Transition, 19> transitions{{
    {PlaybackState::idle, PlaybackEvent::arm, PlaybackState::armed},
    {PlaybackState::idle, PlaybackEvent::estop, PlaybackState::fault},
    {PlaybackState::armed, PlaybackEvent::start, PlaybackState::ramp_in},
    {PlaybackState::armed, PlaybackEvent::disarm, PlaybackState::idle},
    {PlaybackState::armed, PlaybackEvent::stop, PlaybackState::idle},
    {PlaybackState::armed, PlaybackEvent::fault, PlaybackState::fault},
    {PlaybackState::armed, PlaybackEvent::estop, PlaybackState::fault},
    {PlaybackState::ramp_in, PlaybackEvent::ramp_done, PlaybackState::playing},
    {PlaybackState::ramp_in, PlaybackEvent::stop, PlaybackState::ramp_out},
    {PlaybackState::ramp_in, PlaybackEvent::fault, PlaybackState::ramp_out},
    {PlaybackState::ramp_in, PlaybackEvent::estop, PlaybackState::fault},
    {PlaybackState::playing, PlaybackEvent::drive_end, PlaybackState::ramp_out},
    {PlaybackState::playing, PlaybackEvent::stop, PlaybackState::ramp_out},
    {PlaybackState::playing, PlaybackEvent::fault, PlaybackState::ramp_out},
    {PlaybackState::playing, PlaybackEvent::estop, PlaybackState::fault},
    {PlaybackState::ramp_out, PlaybackEvent::ramp_done, PlaybackState::idle},
    {PlaybackState::ramp_out, PlaybackEvent::fault, PlaybackState::ramp_out},
    {PlaybackState::ramp_out, PlaybackEvent::estop, PlaybackState::fault},
    {PlaybackState::fault, PlaybackEvent::reset, PlaybackState::idle},
}};
// FAULT accepts estop too (pressing the button twice is not an error): listed separately so the
// table above stays one row per real change.
inline constexpr Transition fault_estop{PlaybackState::fault, PlaybackEvent::estop, PlaybackState::fault};

// The table's answer, without the latch: nullopt when refused.
constexpr std::optional<PlaybackState> table_next(PlaybackState from, PlaybackEvent event) noexcept {
  if (from == fault_estop.from && event == fault_estop.event) return fault_estop.to;
  for (const Transition& t : transitions) {
    if (t.from == from && t.event == event) return t.to;
  }
  return std::nullopt;
}

class PlaybackStateMachine {
 public:
  PlaybackState state() const noexcept { return state_; }
  const StateRules& current() const noexcept { return rules(state_); }
  // A fault has happened since the last reset (also true while still ramping out of it).
  bool fault_latched() const noexcept { return fault_latched_; }
  bool estopped() const noexcept { return estopped_; }

  // Applies `event`; returns false and changes nothing when the table refuses it.
  bool apply(PlaybackEvent event) noexcept {
    const std::optional<PlaybackState> next = table_next(state_, event);
    if (!next) return false;
    PlaybackState to = *next;
    if (event == PlaybackEvent::fault || event == PlaybackEvent::estop) fault_latched_ = true;
    if (event == PlaybackEvent::estop) estopped_ = true;
    if (state_ == PlaybackState::ramp_out && event == PlaybackEvent::ramp_done && fault_latched_) {
      to = PlaybackState::fault;
    }
    if (event == PlaybackEvent::reset) {
      fault_latched_ = false;
      estopped_ = false;
    }
    state_ = to;
    return true;
  }

 private:
  PlaybackState state_ = PlaybackState::idle;
  bool fault_latched_ = false;
  bool estopped_ = false;
};

}  // namespace rigdrive::daemon
