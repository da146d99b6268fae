#pragma once
// The host side of one playback, tick by tick, as PROTOCOL.md prescribes: per tick t, COMMAND(a,t)
// for every actuator, then SYNC(t); then collect FEEDBACK(a,t) and RESPONSE(j,t) before SYNC(t+1).
// Also sends the host heartbeat every 100 ms, watches node heartbeats and EMCY frames, and counts
// everything that goes wrong (lost samples, bad CRCs, late frames, overruns).
//
// Two pacings, both real features:
// - realtime: the period is the clock (absolute CLOCK_MONOTONIC deadlines). An answer that has
//   not arrived by the end of its period is a lost sample. The rig's mode.
// - lockstep: wait for every answer of tick t, up to `lockstep_timeout` (which then counts as a
//   loss), and send SYNC(t+1) at once. Exact at any speed: for slow vehicle models and for
//   emulated machines that stall.
//
// Real-time contract: the constructor allocates every buffer; arm() and run_tick() allocate
// nothing, take no lock (beyond what the Bus implementation does: none on SocketCAN) and throw
// nothing. Faults are recorded (the first one with its cause and tick), not acted on: the caller
// (the daemon's RT loop) decides to ramp out.

#include "rigdrive/can/bus.hpp"
#include "rigdrive/can/pacing.hpp"
#include "rigdrive/can/protocol.hpp"
#include "rigdrive/rt/clock.hpp"
#include "rigdrive/signal/time_history.hpp"

#include <chrono>
#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

namespace rigdrive::can {

struct SessionConfig {
  int actuators = 2;            // nodes 1..actuators
  int response_channels = 2;    // channels 1..response_channels
  double sample_rate_hz = 204.8;
  double bit_rate = 1e6;
  Pacing pacing = Pacing::lockstep;
  std::chrono::nanoseconds lockstep_timeout = std::chrono::milliseconds(200);
  int max_consecutive_losses = 3;  // per node: this many lost ticks in a row is a fault
  std::chrono::nanoseconds heartbeat_period = std::chrono::milliseconds(100);
  std::chrono::nanoseconds node_heartbeat_timeout = std::chrono::milliseconds(300);
  bool watch_node_heartbeats = true;
  std::chrono::nanoseconds send_timeout = std::chrono::milliseconds(2);
};

// Throws std::invalid_argument naming the bad field, or the bus load when above 70 % worst case.
void validate(const SessionConfig& config);

// Receive filters for the host's socket: FEEDBACK, RESPONSE, EMCY and HEARTBEAT frames.
std::vector<FrameFilter> host_filters();

enum class SessionFault : std::uint8_t {
  none,
  node_silent,         // max_consecutive_losses ticks in a row without a node's answer
  node_heartbeat_lost, // a node's heartbeat missing for node_heartbeat_timeout
  emcy,                // a node reported an emergency
  bus_down,            // the interface went down
  bus_off,             // the controller went bus-off
};
std::string_view to_string(SessionFault f) noexcept;

struct FaultRecord {
  SessionFault kind = SessionFault::none;
  std::uint8_t node = 0;       // actuator 1..32, DAQ 0x40 (response channel in `channel`)
  std::uint8_t channel = 0;    // response channel 1..64 for a silent DAQ channel
  std::uint32_t tick = 0;      // tick at which it was detected
  std::uint16_t error_code = 0;  // EMCY code
};

struct SessionCounters {
  std::uint64_t ticks = 0;
  std::uint64_t complete_ticks = 0;      // every FEEDBACK and RESPONSE of the tick arrived in time
  std::uint64_t lost_feedback = 0;       // FEEDBACK frames missing at the end of their tick
  std::uint64_t lost_responses = 0;      // RESPONSE frames missing at the end of their tick
  std::uint64_t late_frames = 0;         // answers of an earlier tick that came after it closed
  std::uint64_t bad_crc = 0;             // dropped for a bad CRC
  std::uint64_t other_decode_errors = 0; // wrong length, reserved bits
  std::uint64_t duplicate_frames = 0;
  std::uint64_t emcy_frames = 0;
  std::uint64_t send_failures = 0;
  std::uint64_t overruns = 0;            // realtime: a tick started more than a period late
  std::uint64_t lost_samples() const { return lost_feedback + lost_responses; }
};

// The answers of one tick. Spans point into the session's buffers, valid until the next run_tick.
struct TickSample {
  std::uint32_t tick = 0;
  bool complete = false;
  std::span<const std::int32_t> positions_counts;   // [actuator-1]
  std::span<const std::uint8_t> feedback_status;
  std::span<const std::uint8_t> feedback_received;  // 1 = arrived in time
  std::span<const float> responses;                 // [channel-1]
  std::span<const std::uint8_t> response_status;
  std::span<const std::uint8_t> response_received;
};

class PlaybackSession {
 public:
  // Validates the configuration (bus load included) and allocates every buffer.
  PlaybackSession(Bus& bus, SessionConfig config);

  // Starts a playback at tick 0: clears counters and faults, sends the host heartbeat, starts
  // the node heartbeat watch, sets the first deadline (realtime) to now.
  void arm() noexcept;

  // Plays tick t = ticks so far: COMMAND(a, t) with setpoints_counts[a-1] and `flags` for every
  // actuator, then SYNC(t), then collects the tick's answers (see the pacings above).
  // setpoints_counts must hold `actuators` values.
  const TickSample& run_tick(std::span<const std::int32_t> setpoints_counts, std::uint8_t flags) noexcept;

  // Stop (or resume) sending the host heartbeat, e.g. to test the nodes' fault reaction.
  void set_host_heartbeat(bool on) noexcept { host_heartbeat_on_ = on; }

  const SessionConfig& config() const noexcept { return config_; }
  const SessionCounters& counters() const noexcept { return counters_; }
  const FaultRecord& fault() const noexcept { return fault_; }  // the first fault since arm()
  std::uint32_t next_tick() const noexcept { return tick_; }
  // Last EMCY seen (valid when counters().emcy_frames > 0).
  const Emcy& last_emcy() const noexcept { return last_emcy_; }

 private:
  void collect(std::chrono::nanoseconds deadline) noexcept;
  void handle(const Frame& f, std::chrono::nanoseconds now) noexcept;
  void close_tick() noexcept;
  void service_heartbeats(std::chrono::nanoseconds now) noexcept;
  void record_fault(SessionFault kind, std::uint8_t node, std::uint8_t channel, std::uint16_t code) noexcept;

  Bus& bus_;
  SessionConfig config_;
  std::chrono::nanoseconds period_{};
  std::uint32_t tick_ = 0;
  std::chrono::nanoseconds next_start_{};
  std::chrono::nanoseconds last_host_heartbeat_{};
  bool host_heartbeat_on_ = true;
  int outstanding_ = 0;  // answers of the current tick still missing
  std::vector<std::int32_t> positions_;
  std::vector<std::uint8_t> feedback_status_;
  std::vector<std::uint8_t> feedback_received_;
  std::vector<float> responses_;
  std::vector<std::uint8_t> response_status_;
  std::vector<std::uint8_t> response_received_;
  std::vector<int> consecutive_feedback_losses_;
  std::vector<int> consecutive_response_losses_;
  std::vector<std::chrono::nanoseconds> node_heartbeat_seen_;  // actuators, then the DAQ
  TickSample sample_;
  SessionCounters counters_;
  FaultRecord fault_;
  Emcy last_emcy_;
};

}  // namespace rigdrive::can
