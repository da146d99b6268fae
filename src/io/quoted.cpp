#include "rigdrive/io/quoted.hpp"

#include <cstdio>

namespace rigdrive::io {

std::string quoted_bytes(std::string_view bytes, std::size_t max_bytes) {
  std::string out = "'";
  const std::size_t n = bytes.size() < max_bytes ? bytes.size() : max_bytes;
  for (std::size_t i = 0; i < n; ++i) {
    const auto c = static_cast<unsigned char>(bytes[i]);
    if (c >= 0x20 && c < 0x7F && c != '\'' && c != '\\') {
      out += static_cast<char>(c);
    } else {
      char hex[5];
      std::snprintf(hex, sizeof hex, "\\x%02X", c);
      out += hex;
    }
  }
  if (n < bytes.size()) out += "...";
  return out + "'";
}

}  // namespace rigdrive::io
