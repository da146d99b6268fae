#include "rigdrive/can/crc8.hpp"

#include <array>

namespace rigdrive::can {
namespace {

// Table of the CRC of each single byte (MSB first, poly 0x1D), built at compile time.
constexpr std::array<std::uint8_t, 256> make_table() {
  std::array<std::uint8_t, 256> table{};
  for (unsigned byte = 0; byte < 256; ++byte) {
    unsigned crc = byte;
    for (int bit = 0; bit < 8; ++bit) {
      crc = (crc & 0x80U) != 0 ? ((crc << 1) ^ 0x1DU) : (crc << 1);
    }
    table[byte] = static_cast<std::uint8_t>(crc & 0xFFU);
  }
  return table;
}

constexpr std::array<std::uint8_t, 256> crc_table = make_table();

}  // namespace

std::uint8_t crc8_sae_j1850(std::span<const std::uint8_t> bytes) noexcept {
  std::uint8_t crc = 0xFF;
  for (const std::uint8_t b : bytes) crc = crc_table[static_cast<std::uint8_t>(crc ^ b)];
  return static_cast<std::uint8_t>(crc ^ 0xFF);
}

}  // namespace rigdrive::can
