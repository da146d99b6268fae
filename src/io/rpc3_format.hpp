#pragma once
// Constants and byte-order helpers of the RPC III layout, shared by reader and writer. Private
// to io/.

#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstring>

namespace rigdrive::io::rpc3 {

inline constexpr std::size_t kBlockBytes = 512;
inline constexpr std::size_t kRecordBytes = 128;
inline constexpr std::size_t kKeyBytes = 32;
inline constexpr std::size_t kValueBytes = 96;
inline constexpr long long kRecordsPerBlock = 4;
// Limits beyond any real rig (MTS documents up to 256 channels and 16384 points per group);
// they only keep a hostile header from sizing per-channel tables before the size check.
inline constexpr long long kMaxChannels = 4096;
inline constexpr long long kMaxPtsPerGroup = 1 << 24;

inline std::uint16_t load_u16(const std::uint8_t* p, bool big) {
  return big ? static_cast<std::uint16_t>((p[0] << 8) | p[1]) : static_cast<std::uint16_t>((p[1] << 8) | p[0]);
}
inline std::int16_t load_i16(const std::uint8_t* p, bool big) { return std::bit_cast<std::int16_t>(load_u16(p, big)); }
inline float load_f32(const std::uint8_t* p, bool big) {
  std::uint32_t u = 0;
  for (int i = 0; i < 4; ++i) {
    const std::uint32_t b = p[big ? i : 3 - i];
    u = (u << 8) | b;
  }
  return std::bit_cast<float>(u);
}
inline void store_i16(std::uint8_t* p, std::int16_t v, bool big) {
  const auto u = std::bit_cast<std::uint16_t>(v);
  const auto hi = static_cast<std::uint8_t>(u >> 8);
  const auto lo = static_cast<std::uint8_t>(u & 0xffu);
  p[0] = big ? hi : lo;
  p[1] = big ? lo : hi;
}
inline void store_f32(std::uint8_t* p, float v, bool big) {
  const auto u = std::bit_cast<std::uint32_t>(v);
  for (int i = 0; i < 4; ++i) {
    const auto b = static_cast<std::uint8_t>((u >> (8 * i)) & 0xffu);  // i = 0: least significant
    p[big ? 3 - i : i] = b;
  }
}

}  // namespace rigdrive::io::rpc3
