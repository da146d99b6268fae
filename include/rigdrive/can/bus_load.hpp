#pragma once
// Bus load of a rig configuration on classic CAN (PROTOCOL.md, "Bus load"), computed before the
// host arms so a configuration that cannot fit is refused instead of losing samples.
//
// A classic 2.0A frame with n data bytes takes 47 + 8n bits nominal and up to 55 + 10n bits with
// worst-case bit stuffing, interframe space included. Per tick the bus carries N COMMAND (8 bytes)
// + 1 SYNC (4 bytes) + N FEEDBACK (8) + M RESPONSE (8) frames; heartbeats (1 byte) from the N
// actuators, the DAQ and the host come every 100 ms on top.
//
// Note on PROTOCOL.md's example "2 actuators and 2 responses at 204.8 Hz take 16 % nominal, 19 %
// worst case": those round figures count SYNC as a full 8-byte frame (7 x 111 bits x 204.8 Hz =
// 15.9 %, 7 x 135 x 204.8 = 19.4 %). With SYNC's real 4 bytes and the heartbeats this computes
// 15.5 % nominal and 18.8 % worst case; the tests hold both figures.

#include <cstdint>
#include <string>

namespace rigdrive::can {

inline constexpr double max_worst_case_load = 0.70;  // refuse above this fraction
inline constexpr double heartbeat_period_s = 0.100;

constexpr int frame_bits_nominal(int data_bytes) { return 47 + 8 * data_bytes; }
constexpr int frame_bits_worst(int data_bytes) { return 55 + 10 * data_bytes; }

struct BusLoadConfig {
  int actuators = 0;
  int response_channels = 0;
  double sample_rate_hz = 204.8;
  double bit_rate = 1e6;  // bit/s
  bool include_heartbeats = true;
};

struct BusLoad {
  double nominal_bits_per_tick = 0;  // periodic traffic of one tick
  double worst_bits_per_tick = 0;
  double nominal_bits_per_s = 0;     // periodic traffic plus heartbeats
  double worst_bits_per_s = 0;
  double nominal_fraction = 0;       // of the bit rate
  double worst_fraction = 0;
  bool fits() const { return worst_fraction <= max_worst_case_load; }
};

// Throws std::invalid_argument for counts outside the protocol (1..32 actuators, 0..64 response
// channels) or a non-positive rate.
BusLoad compute_bus_load(const BusLoadConfig& config);

// One line for logs and error messages: "2 actuators + 2 responses at 204.8 Hz, 1000 kbit/s:
// 15.5 % nominal, 18.8 % worst case".
std::string describe(const BusLoadConfig& config, const BusLoad& load);

// Throws std::invalid_argument naming the figures when the worst case exceeds 70 %.
void require_bus_load_fits(const BusLoadConfig& config);

}  // namespace rigdrive::can
