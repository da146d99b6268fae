#pragma once
// CRC-8/SAE-J1850, the check byte of every COMMAND, FEEDBACK and RESPONSE frame (PROTOCOL.md):
// polynomial 0x1D, initial value 0xFF, no reflection, final XOR 0xFF. Check value: the CRC of the
// ASCII bytes "123456789" is 0x4B. Table driven, no allocation, callable from the real-time loop.

#include <cstddef>
#include <cstdint>
#include <span>

namespace rigdrive::can {

std::uint8_t crc8_sae_j1850(std::span<const std::uint8_t> bytes) noexcept;

}  // namespace rigdrive::can
