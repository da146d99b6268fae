#pragma once
// The daemon's words about a fault and a response warning (its key=value fields, daemon's
// fault_fields.hpp) said for a person; shared by the play and status sentences.

#include <string>
#include <utility>
#include <vector>

namespace rigdrive::cli {

using Fields = std::vector<std::pair<std::string, std::string>>;

// The value of `key` in `f`, "" when absent.
std::string field(const Fields& f, const std::string& key);

// "the response LEFT_SPINDLE_AZ reached 61.25 m/s^2 at drive sample 500 (2.44 s), beyond its
// abort level of 50 m/s^2" (values to 4 digits) from last_fault=response_abort and its last_fault_* fields; the other causes in
// words, naming the actuator where the fault was about one. `rate_hz` turns samples into seconds
// (0: not said).
std::string fault_words(const Fields& f, double rate_hz);

// "LEFT_SPINDLE_AZ reached 31.5 m/s^2 at drive sample 478 (2.33 s), beyond its warning level of
// 30 m/s^2" from a "warning ..." line of a play's result.
std::string warning_words(const std::string& warning_line);

}  // namespace rigdrive::cli
