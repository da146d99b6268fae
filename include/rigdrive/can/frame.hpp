#pragma once
// One classic CAN 2.0A frame as the bus carries it: identifier, length, payload, and when it was
// received. A plain value (no heap), so the real-time loop can copy frames freely.

#include <array>
#include <cstdint>

namespace rigdrive::can {

inline constexpr std::uint8_t max_payload_bytes = 8;
inline constexpr std::uint32_t max_standard_id = 0x7FF;

struct Frame {
  std::uint32_t id = 0;   // 11-bit standard identifier (0..0x7FF)
  std::uint8_t dlc = 0;   // payload length in bytes, 0..8
  std::array<std::uint8_t, max_payload_bytes> data{};
  // Receive time in nanoseconds: CLOCK_REALTIME from the kernel (SO_TIMESTAMPNS) on SocketCAN,
  // CLOCK_MONOTONIC on the in-process bus; 0 when unknown or for frames built to be sent.
  std::int64_t timestamp_ns = 0;
};

// Payload and identifier equality (the timestamp is not part of what the bus carries).
inline bool same_on_wire(const Frame& a, const Frame& b) {
  if (a.id != b.id || a.dlc != b.dlc) return false;
  for (std::uint8_t i = 0; i < a.dlc && i < max_payload_bytes; ++i) {
    if (a.data[i] != b.data[i]) return false;
  }
  return true;
}

}  // namespace rigdrive::can
