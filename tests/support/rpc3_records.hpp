#pragma once
// Editing one header record of an encoded RPC III file in place: how the tests make files as
// other tools write them (DELTA_T with MTS's 7 digits, a renamed key, a nonsense value) and then
// read them through the real reader.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

namespace rigdrive::test {

// Index of the 128-byte record with this key in an encoded file.
inline std::size_t rpc3_record_of(const std::vector<std::uint8_t>& b, const std::string& key) {
  for (std::size_t i = 0; (i + 1) * 128 <= b.size(); ++i) {
    if (std::strncmp(reinterpret_cast<const char*>(b.data() + i * 128), key.c_str(), 32) == 0) return i;
  }
  ADD_FAILURE() << "no record " << key;
  return 0;
}

inline void rpc3_set_value(std::vector<std::uint8_t>& b, const std::string& key, const std::string& value) {
  const std::size_t r = rpc3_record_of(b, key);
  std::memset(b.data() + r * 128 + 32, 0, 96);
  std::memcpy(b.data() + r * 128 + 32, value.data(), value.size());
}

inline void rpc3_set_key(std::vector<std::uint8_t>& b, const std::string& key, const std::string& new_key) {
  const std::size_t r = rpc3_record_of(b, key);
  std::memset(b.data() + r * 128, 0, 32);
  std::memcpy(b.data() + r * 128, new_key.data(), new_key.size());
}

}  // namespace rigdrive::test
