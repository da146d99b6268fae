#pragma once
// A long, smooth drive for the trailer rig's LEFT_Z and RIGHT_Z, for the tests and benchmarks that
// stream hours of a schedule: two sums of sines (1.3 and 4.1 Hz, 1.4 cm at most, about 0.2 m/s and
// 3.3 m/s^2 at most), RIGHT_Z -0.6 LEFT_Z, tapered linearly to 0 over 2 s at both ends.

#include "rigdrive/signal/time_history.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace rigdrive::test {

// `seconds` at `fs`; `phase` (rad) shifts the 1.3 Hz sine, so two drives of a schedule differ.
inline signal::TimeHistory sine_drive(double seconds, double fs, double phase) {
  const auto n = static_cast<Eigen::Index>(std::lround(seconds * fs));
  signal::TimeHistory d({{"LEFT_Z", "m"}, {"RIGHT_Z", "m"}}, fs, n);
  for (Eigen::Index k = 0; k < n; ++k) {
    const double t = static_cast<double>(k) / fs;
    const double w = std::min(1.0, std::min(t, seconds - t) / 2.0);
    const double x = 0.01 * w * (std::sin(2 * std::numbers::pi * 1.3 * t + phase) + 0.4 * std::sin(2 * std::numbers::pi * 4.1 * t));
    d(k, 0) = x;
    d(k, 1) = -0.6 * x;
  }
  return d;
}

}  // namespace rigdrive::test
