#pragma once
// The daemon's work per tick, on the RT thread: take requests (arm, start, stop, estop, reset),
// compute each actuator's command from the state table (daemon/state.hpp), exchange one tick with
// the rig through can::PlaybackSession (COMMAND frames, SYNC, FEEDBACK/RESPONSE collected within
// the collection window), check the answers, and hand the tick on to the recorder and telemetry.
//
// Faults watched while the nodes are enabled: node silent for max_consecutive_lost ticks in a row
// (lost samples), node heartbeat lost, EMCY, bus down or bus-off (all four detected by the
// session), feedback outside the stroke, feedback status FAULT or INTERLOCK, and the following
// error, and a response beyond its abort_level for abort_count samples in a row. Each becomes a
// FaultEvent with its cause and tick; the state table then ramps out. A response beyond its
// warning_level for warning_count samples in a row is marked in that tick's record (once per
// excursion) and the play goes on.
//
// A reset waits until the e-stop's frames have gone out, and takes a tick of its own: the nodes see
// at least one disabled COMMAND (which acknowledges their fault) between a reset and the next arm.
// Without that, an arm right after an e-stop sent ENABLE|ESTOP, and the nodes faulted again.
//
// RT-safe: tick(). Every buffer is allocated by the constructor; requests arrive through a
// lock-free hand-off (request() is for non-RT threads), records and faults leave through others.

#include "rigdrive/can/playback_session.hpp"
#include "rigdrive/daemon/ramp.hpp"
#include "rigdrive/daemon/state.hpp"
#include "rigdrive/rig/rig_config.hpp"
#include "rigdrive/rt/handoff.hpp"
#include "rigdrive/signal/time_history.hpp"

#include <atomic>
#include <cstdint>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

namespace rigdrive::daemon {

inline constexpr int max_actuators = 32;
inline constexpr int max_responses = 64;

// A checked drive in the RT loop's layout: setpoints in metres, sample-major (all actuators of
// sample 0, then sample 1, ...), in the rig's actuator order. Owned by a non-RT thread, which keeps
// it alive until the engine is back in IDLE or FAULT.
struct StreamRow;
struct LoadedDrive {
  std::vector<double> setpoints_m;
  long long samples = 0;
  int actuators = 0;
  // A streamed drive (a schedule, daemon/schedule_job.hpp): the rows come through this hand-off,
  // filled ahead by a non-RT thread, instead of setpoints_m; `samples` is then the rows to come,
  // for status only: the row marked last ends the drive. A row not there when its tick comes is
  // a fault (drive_underrun), which ramps out like any other.
  rt::Handoff<StreamRow>* stream = nullptr;
};
struct StreamRow {
  double setpoints_m[max_actuators] = {};
  bool last = false;
};
// Converts (after check_drive passed) a drive into the RT layout. Throws like map_drive_channels.
LoadedDrive load_drive(const signal::TimeHistory& drive, const rig::RigConfig& rig);

enum class RequestKind : std::uint8_t { arm, start, stop, estop, reset, disarm };
std::string_view to_string(RequestKind k) noexcept;
struct Request {
  RequestKind kind = RequestKind::stop;
  const LoadedDrive* drive = nullptr;  // arm only
  std::uint64_t id = 0;                // echoed in the outcome; 0 = nobody waits for it
};

// Why the RT side refused a request.
enum class Refusal : std::uint8_t {
  none,
  not_allowed,  // the state table does not accept it in the state it was handled in
  bad_drive,    // arm: no drive, or one that does not fit the rig
};

// The RT side's word on one request, handed to the non-RT side after the tick that handled it:
// the only evidence that a stop or an e-stop happened.
struct RequestOutcome {
  std::uint64_t id = 0;
  RequestKind kind = RequestKind::stop;
  bool done = false;
  Refusal refusal = Refusal::none;
  PlaybackState before = PlaybackState::idle;  // state when the tick handled it
  PlaybackState after = PlaybackState::idle;   // state right after
  std::uint32_t tick = 0;                      // the session's tick that handled it
};

enum class FaultCause : std::uint8_t {
  none,
  lost_samples,        // a node or channel silent for max_consecutive_lost ticks in a row
  heartbeat_lost,      // a node's heartbeat missing for heartbeat_timeout_s
  emcy,                // a node sent EMCY
  bus_down,
  bus_off,
  feedback_stroke,     // feedback outside [stroke_min_m, stroke_max_m]
  node_fault_status,   // FEEDBACK status FAULT or INTERLOCK
  following_error,     // |feedback - previous command| above max_following_error_m
  estop,               // operator emergency stop
  response_abort,      // |response| beyond its abort_level for abort_count samples in a row
  drive_underrun,      // a streamed drive's next row was not there in time
};
std::string_view to_string(FaultCause c) noexcept;

struct FaultEvent {
  std::uint32_t tick = 0;
  FaultCause cause = FaultCause::none;
  std::uint8_t node = 0;       // actuator node, 0x40 for the DAQ, 0 when not about one node
  std::uint8_t channel = 0;    // response channel for a silent DAQ channel
  std::uint16_t code = 0;      // EMCY error code
  double value = 0;            // what was seen (position, error, response) where it applies
  double limit = 0;
  std::int64_t drive_index = -1;  // drive sample commanded in that tick, -1 outside PLAYING
  PlaybackState state = PlaybackState::idle;  // state in which it was detected
};
// One line: "FAULT at tick 1234 in PLAYING: feedback_stroke, node 2, value 0.0512 limit 0.05,
// drive sample 1000".
std::string describe(const FaultEvent& e);

// One tick as the recorder and telemetry see it. Plain and fixed-size: copied by the RT loop.
struct TickRecord {
  std::uint32_t tick = 0;
  std::int64_t monotonic_ns = 0;
  std::int64_t utime_us = 0;                    // CLOCK_REALTIME, for LCM's utime
  PlaybackState state = PlaybackState::idle;    // state the command was computed in
  std::int64_t drive_index = -1;                // drive sample commanded this tick, -1 outside PLAYING
  bool complete = false;                        // every FEEDBACK and RESPONSE arrived
  std::uint8_t actuators = 0;
  std::uint8_t responses = 0;
  std::uint8_t command_flags = 0;
  std::uint32_t feedback_received = 0;          // bit i: actuator i answered
  std::uint64_t response_received = 0;          // bit j: channel j answered
  std::uint64_t response_warning = 0;           // bit j: channel j reached its warning this tick
  double command_m[max_actuators] = {};
  double feedback_m[max_actuators] = {};        // last value held where lost
  std::uint8_t feedback_status[max_actuators] = {};
  float response[max_responses] = {};           // last value held where lost
  std::uint8_t response_status[max_responses] = {};
};

// Counters for status and telemetry, written by the RT thread, read anywhere.
struct EngineStatus {
  std::atomic<PlaybackState> state{PlaybackState::idle};
  std::atomic<std::uint32_t> tick{0};
  std::atomic<std::int64_t> drive_index{-1};
  std::atomic<std::int64_t> drive_samples{0};
  std::atomic<std::uint64_t> ticks{0};
  std::atomic<std::uint64_t> lost_ticks{0};      // ticks with any answer missing, while active
  std::atomic<std::uint64_t> faults{0};
  std::atomic<FaultCause> last_fault{FaultCause::none};
  std::atomic<std::uint32_t> last_fault_tick{0};
  // What the last fault was about (FaultEvent's fields), stored before last_fault.
  std::atomic<std::uint8_t> last_fault_node{0};
  std::atomic<std::uint8_t> last_fault_channel{0};
  std::atomic<std::int64_t> last_fault_drive_index{-1};
  std::atomic<double> last_fault_value{0.0};
  std::atomic<double> last_fault_limit{0.0};
  std::atomic<std::uint64_t> response_warnings{0};  // warnings since start
  std::atomic<std::uint64_t> refused_requests{0};  // requests the state table refused
};
// last_fault is the fault latched since the last reset: reset clears it to none, so a clean
// playback after a reset reports last_fault=none.

class PlaybackEngine {
 public:
  // `session` must be configured for the rig (nodes 1..N, channels 1..M). The hand-offs are
  // optional (nullptr: not handed on).
  PlaybackEngine(const rig::RigConfig& rig, can::PlaybackSession& session, rt::Handoff<TickRecord>* recorder,
                 rt::Handoff<TickRecord>* telemetry, rt::Handoff<FaultEvent>* faults,
                 rt::Handoff<RequestOutcome>* outcomes = nullptr);

  // Non-RT: queues a request for the next tick (serialised among non-RT callers by a mutex the RT
  // side never touches). False when the request queue is full.
  bool request(const Request& r);

  // RT: one tick.
  void tick() noexcept;

  const EngineStatus& status() const noexcept { return status_; }
  PlaybackState state() const noexcept { return machine_.state(); }

 private:
  void handle(const Request& r) noexcept;
  void raise(FaultEvent e) noexcept;
  void check_answers(const can::TickSample& s, PlaybackState tick_state) noexcept;
  // The response levels: sets record_.response_warning, raises response_abort.
  void check_responses(const can::TickSample& s, std::int64_t drive_index) noexcept;
  void start_ramp_out() noexcept;
  void play_stream_row(std::int64_t& drive_index) noexcept;

  rig::RigConfig rig_;
  can::PlaybackSession& session_;
  rt::Handoff<TickRecord>* recorder_;
  rt::Handoff<TickRecord>* telemetry_;
  rt::Handoff<FaultEvent>* faults_;
  rt::Handoff<RequestOutcome>* outcomes_;
  rt::Handoff<Request> requests_;
  std::mutex request_mutex_;  // producer side only

  PlaybackStateMachine machine_;
  Ramp ramp_;
  const LoadedDrive* drive_ = nullptr;
  long long drive_index_ = 0;
  int n_ = 0;
  int m_ = 0;
  int estop_ticks_left_ = 0;
  std::optional<Request> waiting_reset_;  // a reset that came while ESTOP frames were still due
  bool session_fault_seen_ = false;
  double hold_m_[max_actuators] = {};
  double command_m_[max_actuators] = {};       // this tick's command
  double last_command_m_[max_actuators] = {};  // previous tick's command
  std::int32_t counts_[max_actuators] = {};
  int beyond_warning_[max_responses] = {};  // consecutive samples beyond warning_level
  int beyond_abort_[max_responses] = {};    // consecutive samples beyond abort_level
  TickRecord record_;
  EngineStatus status_;
};

}  // namespace rigdrive::daemon

namespace rigdrive::daemon {
// The CAN session for this rig. The daemon's RT loop (rt::PeriodicLoop) owns the clock, so the
// session always runs its exchange "lockstep" within a collection window: in realtime pacing the
// window is `realtime_window` of the period (answers later than that are lost samples, as
// PROTOCOL.md requires answers before SYNC(t+1)); in lockstep pacing it is lockstep_timeout_s.
can::SessionConfig session_config(const rig::RigConfig& rig, double realtime_window = 0.8);
}  // namespace rigdrive::daemon
