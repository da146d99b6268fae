#pragma once
// Strict number parsing and shortest round-trip formatting for the text in file headers and CSV
// cells. Private to io/.

#include <optional>
#include <string>
#include <string_view>

namespace rigdrive::io::detail {

// Leading and trailing blanks (space, tab, CR, LF) removed.
std::string_view trim(std::string_view s);

// The whole (trimmed) text as an integer; nullopt if anything else is there. Accepts "2048",
// "+2048" and an integral decimal such as "2048.0" (some writers store counts that way).
std::optional<long long> parse_integer(std::string_view s);

// The whole (trimmed) text as a finite or infinite double; nullopt if it is not a number.
// Accepts Fortran's D exponent ("1.0D-03"), which old RPC writers use.
std::optional<double> parse_double(std::string_view s);

// Shortest text that parses back to exactly `x`.
std::string format_double(double x);

}  // namespace rigdrive::io::detail
