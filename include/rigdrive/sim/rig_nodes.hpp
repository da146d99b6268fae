#pragma once
// The rig's nodes, simulated: N actuator controllers and one response DAQ answering PROTOCOL.md
// on a Bus, with a Plant behind them. This is what rigdrive-sim runs on vcan0, and what the tests
// run on the in-process bus.
//
// Per SYNC(t): every actuator samples its position and the DAQ every channel (Plant::step samples
// first), each actuator sends FEEDBACK(a, t) and the DAQ RESPONSE(j, t); then each actuator
// latches COMMAND(a, t) as its target until SYNC(t+1). An actuator without a valid COMMAND for
// tick t holds its last setpoint and sets BAD_COMMAND. Heartbeats every 100 ms (BOOT once, then
// PRE_OPERATIONAL until the first SYNC, OPERATIONAL, STOPPED after a fault reaction).
//
// Host heartbeat watch: armed by the first host heartbeat; when it stays away for
// host_heartbeat_timeout, every actuator performs its fault reaction: EMCY, then a ramp of its
// target from where it is to hold_position_m over hold_ramp, then disable. The ramp runs on the
// nodes' own clock at the sample rate when no SYNC comes (a silent host sends none). ESTOP in a
// COMMAND starts the same reaction. The fault stays latched until the host heartbeat is back and
// a COMMAND arrives with ENABLE clear (the host acknowledges by disabling).
//
// Fault injection for tests (FaultInjection): drop answers, corrupt their CRC, delay them, or
// let a node (or all) stop answering from a given tick on.

#include "rigdrive/can/bus.hpp"
#include "rigdrive/can/protocol.hpp"
#include "rigdrive/sim/plant.hpp"

#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>
#include <random>
#include <stop_token>
#include <string>
#include <vector>

namespace rigdrive::sim {

// Error codes the simulated nodes put in EMCY frames (PROTOCOL.md leaves codes to the node; these
// follow CANopen's classes where one fits).
namespace emcy_codes {
inline constexpr std::uint16_t host_heartbeat_lost = 0x8130;  // CANopen: heartbeat error
inline constexpr std::uint16_t estop = 0x1001;                // ESTOP flag received
inline constexpr std::uint16_t stroke_limit = 0xFF01;         // stroke limit reached
}  // namespace emcy_codes

struct FaultInjection {
  double drop_probability = 0;         // each FEEDBACK/RESPONSE frame is dropped with this probability
  double corrupt_crc_probability = 0;  // each FEEDBACK/RESPONSE frame gets a wrong CRC byte
  std::chrono::nanoseconds answer_delay{0};  // wait this long after SYNC before answering
  std::int64_t silent_from_tick = -1;  // from this tick on, stop answering (-1 = never)
  int silent_node = 0;                 // 0: every node; a: only actuator a; 0x40: only the DAQ
  std::uint32_t seed = 1;              // for the random draws, so a run is reproducible
};
// Parses one --fault option: "drop=0.01", "corrupt=0.02", "delay=3ms" (us, ms, s),
// "silent=1000" (all nodes from tick 1000), "silent=1000:2" (actuator 2), "seed=7".
// Throws std::invalid_argument naming the bad text.
void apply_fault_option(FaultInjection& faults, const std::string& option);

struct NodeConfig {
  double scale_m = 1e-6;  // metres per count of FEEDBACK/COMMAND positions
  std::chrono::nanoseconds heartbeat_period = std::chrono::milliseconds(100);
  std::chrono::nanoseconds host_heartbeat_timeout = std::chrono::milliseconds(300);
  std::chrono::nanoseconds hold_ramp = std::chrono::milliseconds(500);
  double hold_position_m = 0;
  std::chrono::nanoseconds send_timeout = std::chrono::milliseconds(5);
  FaultInjection faults;
};

struct NodeCounters {
  std::atomic<std::uint64_t> syncs{0};
  std::atomic<std::uint64_t> commands_accepted{0};
  std::atomic<std::uint64_t> bad_commands{0};       // CRC, reserved bits, or wrong tick at SYNC
  std::atomic<std::uint64_t> missing_commands{0};   // no COMMAND for the tick at SYNC
  std::atomic<std::uint64_t> answers_sent{0};
  std::atomic<std::uint64_t> answers_dropped{0};    // by fault injection
  std::atomic<std::uint64_t> answers_corrupted{0};  // by fault injection
  std::atomic<std::uint64_t> emcy_sent{0};
  std::atomic<std::uint64_t> heartbeats_sent{0};
  std::atomic<std::uint64_t> fault_reactions{0};
  std::atomic<std::uint64_t> own_clock_steps{0};    // plant steps taken without SYNC (ramping)
};

class RigNodes {
 public:
  // Actuator nodes 1..plant.actuators(), response channels 1..plant.responses().
  RigNodes(std::unique_ptr<Plant> plant, can::Bus& bus, NodeConfig config);

  // Handles one received frame at monotonic time `now`.
  void on_frame(const can::Frame& frame, std::chrono::nanoseconds now);
  // Time-driven duties: heartbeats, the host heartbeat watch, ramp steps without SYNC.
  void on_time(std::chrono::nanoseconds now);
  // Receives and handles frames until `stop` is requested (the body of rigdrive-sim).
  void run(std::stop_token stop);

  const NodeCounters& counters() const { return counters_; }
  const Plant& plant() const { return *plant_; }
  bool in_fault() const { return fault_.load(std::memory_order_relaxed); }
  bool enabled(int actuator) const;  // 1-based
  // Receive filters for the nodes' socket: SYNC, COMMAND, host heartbeat.
  static std::vector<can::FrameFilter> filters();

 private:
  struct Actuator {
    bool have_command = false;    // a COMMAND passed its checks since the last SYNC
    std::uint16_t command_tick = 0;
    std::int32_t command_counts = 0;
    std::uint8_t command_flags = 0;
    bool bad_command = false;     // set for the next FEEDBACK
    bool enabled = false;
    bool at_limit = false;
    double target_m = 0;          // what the servo follows now
    double ramp_from_m = 0;
  };

  void on_sync(std::uint32_t tick, std::chrono::nanoseconds now);
  void on_command(const can::Frame& frame);
  void start_fault_reaction(std::uint16_t code, std::uint32_t tick, std::chrono::nanoseconds now);
  void update_ramp(std::chrono::nanoseconds now);
  void step_plant();
  void send_heartbeats();
  void send_answer(can::Frame frame);
  bool node_silent(int node) const;
  std::uint8_t feedback_status(const Actuator& a) const;

  std::unique_ptr<Plant> plant_;
  can::Bus& bus_;
  NodeConfig config_;
  std::vector<Actuator> actuators_;
  std::vector<double> setpoints_, positions_, responses_;
  std::chrono::nanoseconds period_{};
  std::chrono::nanoseconds next_heartbeat_{};
  std::chrono::nanoseconds last_host_heartbeat_{};
  std::chrono::nanoseconds last_sync_{};
  std::chrono::nanoseconds fault_start_{};
  std::chrono::nanoseconds next_own_step_{};
  bool host_watch_armed_ = false;
  bool host_heartbeat_present_ = false;
  bool seen_sync_ = false;
  bool booted_ = false;
  std::atomic<bool> fault_{false};
  bool stopped_ = false;  // ramp finished, actuators disabled
  std::int64_t last_tick_ = -1;
  std::mt19937 rng_;
  std::uniform_real_distribution<double> uniform_{0.0, 1.0};
  NodeCounters counters_;
};

}  // namespace rigdrive::sim
