#pragma once
// The frames of the rig CAN protocol, version 1 (docs/protocol.md; the team's PROTOCOL.md is the
// contract that real actuator controllers are written against): identifiers, field layouts, flag bits, and a codec.
//
// Every function here is real-time safe: no allocation, no exceptions, no locks. Decoding errors
// are values (DecodeError) that the caller counts (DecodeCounters) and drops, because a bad frame
// on a rig bus is an event to count, not a reason to unwind the control loop.
//
// Layouts (all little-endian; byte offsets):
//   SYNC      0x080      DLC 4  0-3 u32 tick
//   EMCY      0x080 + a  DLC 8  0-1 u16 error code, 2 u8 status, 3 reserved 0, 4-7 u32 tick
//   FEEDBACK  0x180 + a  DLC 8  0-3 i32 position [counts], 4-5 u16 tick, 6 u8 status, 7 u8 crc
//   COMMAND   0x200 + a  DLC 8  0-3 i32 setpoint [counts], 4-5 u16 tick, 6 u8 flags, 7 u8 crc
//   RESPONSE  0x280 + j  DLC 8  0-3 f32 value [SI], 4-5 u16 tick, 6 u8 status, 7 u8 crc
//   HEARTBEAT 0x700 + n  DLC 1  0 u8 state     (n = actuator 1..32, DAQ 0x40, host 0x7F)
// crc = CRC-8/SAE-J1850 over bytes 0-6.

#include "rigdrive/can/frame.hpp"

#include <cstdint>
#include <string_view>

namespace rigdrive::can {

inline constexpr std::uint8_t protocol_version = 1;

namespace ids {
inline constexpr std::uint32_t sync = 0x080;
inline constexpr std::uint32_t emcy_base = 0x080;       // + actuator 1..32
inline constexpr std::uint32_t feedback_base = 0x180;   // + actuator 1..32
inline constexpr std::uint32_t command_base = 0x200;    // + actuator 1..32
inline constexpr std::uint32_t response_base = 0x280;   // + response channel 1..64
inline constexpr std::uint32_t heartbeat_base = 0x700;  // + heartbeat node
}  // namespace ids

inline constexpr std::uint8_t max_actuators = 32;        // actuators a = 1..32
inline constexpr std::uint8_t max_response_channels = 64;  // response channels j = 1..64
inline constexpr std::uint8_t daq_node = 0x40;            // heartbeat node of the response DAQ
inline constexpr std::uint8_t host_node = 0x7F;           // heartbeat node of the host

// COMMAND flags (byte 6). Other bits must be 0.
namespace command_flags {
inline constexpr std::uint8_t enable = 0x01;  // servo follows the setpoint
inline constexpr std::uint8_t hold = 0x02;    // keep the last accepted setpoint
inline constexpr std::uint8_t estop = 0x80;   // perform the node's own fault reaction now
inline constexpr std::uint8_t defined = enable | hold | estop;
}  // namespace command_flags

// FEEDBACK status (byte 6); EMCY carries the same status in byte 2.
namespace feedback_status {
inline constexpr std::uint8_t enabled = 0x01;
inline constexpr std::uint8_t fault = 0x02;
inline constexpr std::uint8_t limit = 0x04;        // stroke limit reached
inline constexpr std::uint8_t interlock = 0x08;    // hydraulic pressure off
inline constexpr std::uint8_t bad_command = 0x10;  // last COMMAND failed its CRC or tick check
}  // namespace feedback_status

// RESPONSE status (byte 6).
namespace response_status {
inline constexpr std::uint8_t valid = 0x01;
inline constexpr std::uint8_t overrange = 0x02;
}  // namespace response_status

// HEARTBEAT state (byte 0). Kept as a raw byte in Heartbeat so an unknown state is seen, not lost.
enum class NodeState : std::uint8_t {
  boot = 0x00,
  stopped = 0x04,
  operational = 0x05,
  pre_operational = 0x7F,
};
std::string_view to_string(NodeState state) noexcept;

struct Sync {
  std::uint32_t tick = 0;
};
struct Emcy {
  std::uint8_t actuator = 0;  // 1..32
  std::uint16_t error_code = 0;
  std::uint8_t status = 0;  // feedback_status bits
  std::uint32_t tick = 0;
};
struct Feedback {
  std::uint8_t actuator = 0;  // 1..32
  std::int32_t position_counts = 0;
  std::uint16_t tick = 0;  // low 16 bits of the tick
  std::uint8_t status = 0;
};
struct Command {
  std::uint8_t actuator = 0;  // 1..32
  std::int32_t setpoint_counts = 0;
  std::uint16_t tick = 0;  // low 16 bits of the tick
  std::uint8_t flags = 0;
};
struct Response {
  std::uint8_t channel = 0;  // 1..64
  float value = 0.0F;        // SI unit of the channel
  std::uint16_t tick = 0;    // low 16 bits of the tick
  std::uint8_t status = 0;
};
struct Heartbeat {
  std::uint8_t node = 0;   // actuator 1..32, daq_node, or host_node
  std::uint8_t state = 0;  // a NodeState value
};

// What an identifier is, and whose.
enum class FrameKind : std::uint8_t { sync, emcy, feedback, command, response, heartbeat, unknown };
struct FrameClass {
  FrameKind kind = FrameKind::unknown;
  std::uint8_t node = 0;  // actuator, response channel, or heartbeat node; 0 for SYNC/unknown
};
FrameClass classify(std::uint32_t id) noexcept;
std::string_view to_string(FrameKind kind) noexcept;

// Encoding: preconditions (node numbers in range) are the caller's, checked once when the rig
// configuration is validated; out-of-range nodes produce an identifier outside the kind's range.
Frame encode(const Sync& m) noexcept;
Frame encode(const Emcy& m) noexcept;
Frame encode(const Feedback& m) noexcept;
Frame encode(const Command& m) noexcept;
Frame encode(const Response& m) noexcept;
Frame encode(const Heartbeat& m) noexcept;

enum class DecodeError : std::uint8_t {
  none = 0,
  wrong_id,        // the identifier is not this frame kind
  wrong_dlc,       // length differs from PROTOCOL.md
  bad_crc,         // CRC-8 over bytes 0-6 does not match byte 7
  reserved_bits,   // COMMAND flags or EMCY reserved byte not 0 (v1 says they are 0)
  count_
};
std::string_view to_string(DecodeError error) noexcept;

// Decoders write `out` only when they return DecodeError::none.
DecodeError decode(const Frame& f, Sync& out) noexcept;
DecodeError decode(const Frame& f, Emcy& out) noexcept;
DecodeError decode(const Frame& f, Feedback& out) noexcept;
DecodeError decode(const Frame& f, Command& out) noexcept;
DecodeError decode(const Frame& f, Response& out) noexcept;
DecodeError decode(const Frame& f, Heartbeat& out) noexcept;

// Tally of decode results, one counter per error; plain integers so the RT loop can own one.
struct DecodeCounters {
  std::uint64_t by_error[static_cast<int>(DecodeError::count_)] = {};
  // Counts `e` and returns true when it is DecodeError::none (so `if (counters.ok(decode(...)))`).
  bool ok(DecodeError e) noexcept {
    ++by_error[static_cast<int>(e)];
    return e == DecodeError::none;
  }
  std::uint64_t operator[](DecodeError e) const noexcept { return by_error[static_cast<int>(e)]; }
  std::uint64_t errors() const noexcept;
};

// Tick matching: FEEDBACK, COMMAND and RESPONSE carry only the low 16 bits of the u32 tick.
inline constexpr std::uint16_t tick_low(std::uint32_t tick) noexcept {
  return static_cast<std::uint16_t>(tick & 0xFFFFU);
}
inline constexpr bool tick_matches(std::uint16_t low, std::uint32_t tick) noexcept {
  return low == tick_low(tick);
}
// The u32 tick whose low 16 bits are `low` and that lies nearest to `reference` (within
// -32768..+32767 of it): tells a late frame of tick t-1 from a frame of tick t+65535.
std::uint32_t expand_tick(std::uint16_t low, std::uint32_t reference) noexcept;

}  // namespace rigdrive::can
