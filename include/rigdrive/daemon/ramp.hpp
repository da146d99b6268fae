#pragma once
// The smooth moves of the daemon: ramp in (hold -> first drive sample) and ramp out (last command
// -> hold, on every stop and every fault). A raised cosine over N ticks: position continuous,
// velocity zero at both ends, so the recorded command shows a ramp and never a step.
//
//   x_k = from + (to - from) * (1 - cos(pi k / N)) / 2,   k = 1..N   (x_N = to exactly)
//
// Peak velocity pi d / (2 T), peak acceleration pi^2 d / (2 T^2) for a distance d over T = N / fs
// (drive_check.cpp checks them against each actuator's limits before arming).
// RT-safe: fixed arrays, no allocation, noexcept.

#include <array>
#include <cmath>
#include <cstdint>
#include <numbers>

namespace rigdrive::daemon {

inline constexpr int max_ramp_channels = 32;

class Ramp {
 public:
  // Starts a ramp of `ticks` (>= 1) ticks for `channels` channels from `from` to `to`.
  void start(const double* from, const double* to, int channels, int ticks) noexcept {
    channels_ = channels < max_ramp_channels ? channels : max_ramp_channels;
    ticks_ = ticks < 1 ? 1 : ticks;
    for (int c = 0; c < channels_; ++c) {
      from_[c] = from[c];
      to_[c] = to[c];
    }
    k_ = 0;
  }
  // Writes the next tick's setpoints to `out`; returns true when this was the last tick.
  bool next(double* out) noexcept {
    if (k_ < ticks_) ++k_;
    const double w = k_ >= ticks_ ? 1.0 : 0.5 * (1.0 - std::cos(std::numbers::pi * k_ / ticks_));
    for (int c = 0; c < channels_; ++c) out[c] = k_ >= ticks_ ? to_[c] : from_[c] + (to_[c] - from_[c]) * w;
    return k_ >= ticks_;
  }
  bool done() const noexcept { return k_ >= ticks_; }
  int ticks() const noexcept { return ticks_; }

 private:
  std::array<double, max_ramp_channels> from_{};
  std::array<double, max_ramp_channels> to_{};
  int channels_ = 0;
  int ticks_ = 1;
  int k_ = 0;
};

}  // namespace rigdrive::daemon
