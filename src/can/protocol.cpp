#include "rigdrive/can/protocol.hpp"

#include "rigdrive/can/crc8.hpp"

#include <bit>
#include <span>

namespace rigdrive::can {
namespace {

// Little-endian field access, written out byte by byte so the layout does not depend on the
// host's byte order.
void put_u16(Frame& f, int at, std::uint16_t v) noexcept {
  f.data[at] = static_cast<std::uint8_t>(v & 0xFFU);
  f.data[at + 1] = static_cast<std::uint8_t>(v >> 8);
}
void put_u32(Frame& f, int at, std::uint32_t v) noexcept {
  for (int i = 0; i < 4; ++i) f.data[at + i] = static_cast<std::uint8_t>((v >> (8 * i)) & 0xFFU);
}
std::uint16_t get_u16(const Frame& f, int at) noexcept {
  return static_cast<std::uint16_t>(f.data[at] | (f.data[at + 1] << 8));
}
std::uint32_t get_u32(const Frame& f, int at) noexcept {
  std::uint32_t v = 0;
  for (int i = 0; i < 4; ++i) v |= static_cast<std::uint32_t>(f.data[at + i]) << (8 * i);
  return v;
}

std::uint8_t crc_of(const Frame& f) noexcept {
  return crc8_sae_j1850(std::span<const std::uint8_t>(f.data.data(), 7));
}

void seal(Frame& f) noexcept { f.data[7] = crc_of(f); }

// The common checks of the three CRC-protected 8-byte frames.
DecodeError check_crc_frame(const Frame& f, FrameKind kind) noexcept {
  if (classify(f.id).kind != kind) return DecodeError::wrong_id;
  if (f.dlc != 8) return DecodeError::wrong_dlc;
  if (crc_of(f) != f.data[7]) return DecodeError::bad_crc;
  return DecodeError::none;
}

std::uint8_t node_of(std::uint32_t id, std::uint32_t base) noexcept {
  return static_cast<std::uint8_t>(id - base);
}

}  // namespace

std::string_view to_string(NodeState state) noexcept {
  switch (state) {
    case NodeState::boot: return "BOOT";
    case NodeState::stopped: return "STOPPED";
    case NodeState::operational: return "OPERATIONAL";
    case NodeState::pre_operational: return "PRE_OPERATIONAL";
  }
  return "UNKNOWN";
}

std::string_view to_string(FrameKind kind) noexcept {
  switch (kind) {
    case FrameKind::sync: return "SYNC";
    case FrameKind::emcy: return "EMCY";
    case FrameKind::feedback: return "FEEDBACK";
    case FrameKind::command: return "COMMAND";
    case FrameKind::response: return "RESPONSE";
    case FrameKind::heartbeat: return "HEARTBEAT";
    case FrameKind::unknown: break;
  }
  return "UNKNOWN";
}

std::string_view to_string(DecodeError error) noexcept {
  switch (error) {
    case DecodeError::none: return "ok";
    case DecodeError::wrong_id: return "wrong identifier";
    case DecodeError::wrong_dlc: return "wrong length";
    case DecodeError::bad_crc: return "bad CRC";
    case DecodeError::reserved_bits: return "reserved bits set";
    case DecodeError::count_: break;
  }
  return "unknown error";
}

FrameClass classify(std::uint32_t id) noexcept {
  const auto in = [id](std::uint32_t base, std::uint32_t count) {
    return id > base && id <= base + count;
  };
  if (id == ids::sync) return {FrameKind::sync, 0};
  if (in(ids::emcy_base, max_actuators)) return {FrameKind::emcy, node_of(id, ids::emcy_base)};
  if (in(ids::feedback_base, max_actuators)) {
    return {FrameKind::feedback, node_of(id, ids::feedback_base)};
  }
  if (in(ids::command_base, max_actuators)) {
    return {FrameKind::command, node_of(id, ids::command_base)};
  }
  if (in(ids::response_base, max_response_channels)) {
    return {FrameKind::response, node_of(id, ids::response_base)};
  }
  if (in(ids::heartbeat_base, max_actuators) || id == ids::heartbeat_base + daq_node ||
      id == ids::heartbeat_base + host_node) {
    return {FrameKind::heartbeat, node_of(id, ids::heartbeat_base)};
  }
  return {FrameKind::unknown, 0};
}

Frame encode(const Sync& m) noexcept {
  Frame f;
  f.id = ids::sync;
  f.dlc = 4;
  put_u32(f, 0, m.tick);
  return f;
}

Frame encode(const Emcy& m) noexcept {
  Frame f;
  f.id = ids::emcy_base + m.actuator;
  f.dlc = 8;
  put_u16(f, 0, m.error_code);
  f.data[2] = m.status;
  f.data[3] = 0;
  put_u32(f, 4, m.tick);
  return f;
}

Frame encode(const Feedback& m) noexcept {
  Frame f;
  f.id = ids::feedback_base + m.actuator;
  f.dlc = 8;
  put_u32(f, 0, static_cast<std::uint32_t>(m.position_counts));
  put_u16(f, 4, m.tick);
  f.data[6] = m.status;
  seal(f);
  return f;
}

Frame encode(const Command& m) noexcept {
  Frame f;
  f.id = ids::command_base + m.actuator;
  f.dlc = 8;
  put_u32(f, 0, static_cast<std::uint32_t>(m.setpoint_counts));
  put_u16(f, 4, m.tick);
  f.data[6] = m.flags;
  seal(f);
  return f;
}

Frame encode(const Response& m) noexcept {
  Frame f;
  f.id = ids::response_base + m.channel;
  f.dlc = 8;
  put_u32(f, 0, std::bit_cast<std::uint32_t>(m.value));
  put_u16(f, 4, m.tick);
  f.data[6] = m.status;
  seal(f);
  return f;
}

Frame encode(const Heartbeat& m) noexcept {
  Frame f;
  f.id = ids::heartbeat_base + m.node;
  f.dlc = 1;
  f.data[0] = m.state;
  return f;
}

DecodeError decode(const Frame& f, Sync& out) noexcept {
  if (f.id != ids::sync) return DecodeError::wrong_id;
  if (f.dlc != 4) return DecodeError::wrong_dlc;
  out.tick = get_u32(f, 0);
  return DecodeError::none;
}

DecodeError decode(const Frame& f, Emcy& out) noexcept {
  if (classify(f.id).kind != FrameKind::emcy) return DecodeError::wrong_id;
  if (f.dlc != 8) return DecodeError::wrong_dlc;
  if (f.data[3] != 0) return DecodeError::reserved_bits;
  out.actuator = node_of(f.id, ids::emcy_base);
  out.error_code = get_u16(f, 0);
  out.status = f.data[2];
  out.tick = get_u32(f, 4);
  return DecodeError::none;
}

DecodeError decode(const Frame& f, Feedback& out) noexcept {
  if (const DecodeError e = check_crc_frame(f, FrameKind::feedback); e != DecodeError::none) {
    return e;
  }
  out.actuator = node_of(f.id, ids::feedback_base);
  out.position_counts = static_cast<std::int32_t>(get_u32(f, 0));
  out.tick = get_u16(f, 4);
  out.status = f.data[6];
  return DecodeError::none;
}

DecodeError decode(const Frame& f, Command& out) noexcept {
  if (const DecodeError e = check_crc_frame(f, FrameKind::command); e != DecodeError::none) {
    return e;
  }
  // A COMMAND moves hydraulics: a flag this version does not define is refused, not guessed at.
  if ((f.data[6] & ~command_flags::defined) != 0) return DecodeError::reserved_bits;
  out.actuator = node_of(f.id, ids::command_base);
  out.setpoint_counts = static_cast<std::int32_t>(get_u32(f, 0));
  out.tick = get_u16(f, 4);
  out.flags = f.data[6];
  return DecodeError::none;
}

DecodeError decode(const Frame& f, Response& out) noexcept {
  if (const DecodeError e = check_crc_frame(f, FrameKind::response); e != DecodeError::none) {
    return e;
  }
  out.channel = node_of(f.id, ids::response_base);
  out.value = std::bit_cast<float>(get_u32(f, 0));
  out.tick = get_u16(f, 4);
  out.status = f.data[6];
  return DecodeError::none;
}

DecodeError decode(const Frame& f, Heartbeat& out) noexcept {
  if (classify(f.id).kind != FrameKind::heartbeat) return DecodeError::wrong_id;
  if (f.dlc != 1) return DecodeError::wrong_dlc;
  out.node = node_of(f.id, ids::heartbeat_base);
  out.state = f.data[0];
  return DecodeError::none;
}

std::uint64_t DecodeCounters::errors() const noexcept {
  std::uint64_t n = 0;
  for (int e = 1; e < static_cast<int>(DecodeError::count_); ++e) n += by_error[e];
  return n;
}

std::uint32_t expand_tick(std::uint16_t low, std::uint32_t reference) noexcept {
  // Signed 16-bit distance from the reference's low bits, applied in modulo-2^32 arithmetic.
  const auto delta = static_cast<std::int16_t>(static_cast<std::uint16_t>(low - tick_low(reference)));
  return reference + static_cast<std::uint32_t>(static_cast<std::int32_t>(delta));
}

}  // namespace rigdrive::can
