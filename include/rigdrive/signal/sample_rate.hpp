#pragma once
// When a time history runs at a given rate: the one rule for every place that compares rates
// (the daemon's drive check, the campaign's target and noise, the drive solve, identification).
//
// A rate read from a file is known only to the digits its text holds. MTS and nCode write
// DELTA_T with 7 significant digits, so a 204.8 Hz drive from them carries 4.882812E-03 or
// 4.882813E-03 (1/204.8 s is 4.8828125E-03 exactly): 204.80004 or 204.79996 Hz. That is the
// rig's rate to the precision of the text, and it plays; a rate further off is another rate and
// is refused, with both rates printed to the digits that tell them apart.
//
// TimeHistory::rate_precision() carries how well the rate is known (relative); rates computed
// here have 0 and are compared to 1e-9, the rounding of arithmetic on them.

#include "rigdrive/signal/time_history.hpp"

#include <string>
#include <utility>

namespace rigdrive::signal {

// The relative difference two rates known exactly may have and still be the same rate.
inline constexpr double kRateRoundoff = 1e-9;

// Whether `history` runs at `rate_hz` (a rate known exactly, e.g. the rig's).
bool same_rate(const TimeHistory& history, double rate_hz);
// Whether two histories run at the same rate, each known to its own precision.
bool same_rate(const TimeHistory& a, const TimeHistory& b);

// "204.599 Hz (+-4.1e-05 Hz, the digits of its file's DELTA_T) against the rig's rate 204.8 Hz":
// what a refusal says, `against` naming the other rate ("the rig's rate", "the model's rate").
std::string describe_rates(const TimeHistory& history, double rate_hz, const std::string& against);

// Checks same_rate() and then gives `history` exactly `rate_hz` (a file's 204.80004 Hz becomes
// the rig's 204.8), so that everything computed from it runs at the rig's rate. Throws
// std::invalid_argument "<what> runs at ..., <against> ..." when the rates differ.
void take_rate(TimeHistory& history, double rate_hz, const std::string& what, const std::string& against);

// `a` and `b` as text with the fewest significant digits (at least `min_digits`) at which they
// read differently, or the shortest exact text when they are equal: a refusal never reads
// "204.8 against 204.8".
std::pair<std::string, std::string> texts_apart(double a, double b, int min_digits = 6);

}  // namespace rigdrive::signal
