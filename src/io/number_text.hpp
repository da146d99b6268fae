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

// One unit in the last digit the (trimmed) number text holds: 1e-9 for "4.882812E-03", 1e-3 for
// "0.004". nullopt when the text is not a plain decimal number.
std::optional<double> last_digit_unit(std::string_view s);

// DELTA_T's text for a sample rate, "%.nE" as RPC III headers carry reals: the fewest digits, at
// least the 7 significant ones MTS and nCode write, from which the rate reads back exactly as
// 1 / DELTA_T (1/204.8 s = 4.8828125E-03 must not become 204.80001 Hz); failing that, the time
// step itself exactly. A rate read from a 7-digit file and written again keeps its 7 digits.
std::string delta_t_text(double sample_rate_hz);

// Shortest text that parses back to exactly `x`.
std::string format_double(double x);

}  // namespace rigdrive::io::detail
