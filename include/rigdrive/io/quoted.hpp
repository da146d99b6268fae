#pragma once
// Text from a file as an error message shows it. Files carry any bytes, and a message printed to
// a terminal must not carry an escape sequence or a control character from them: the text comes
// in single quotes, every byte outside printable ASCII (and the quote and backslash themselves)
// as \xNN, cut after `max_bytes` bytes with "..." so one bad line cannot flood the screen.

#include <cstddef>
#include <string>
#include <string_view>

namespace rigdrive::io {

std::string quoted_bytes(std::string_view bytes, std::size_t max_bytes = 80);

}  // namespace rigdrive::io
