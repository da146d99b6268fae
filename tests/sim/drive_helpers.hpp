#pragma once
// Drives for the plant tests: band-limited random noise, uncorrelated between channels.

#include "rigdrive/signal/time_history.hpp"

#include <cmath>
#include <numbers>
#include <random>

namespace rigdrive::sim::test {

// Gaussian noise through a two-pole low-pass at `cutoff_hz` (forward and backward, so no lag),
// scaled to RMS `rms_m` per channel, with 0.25 s cosine tapers at both ends.
inline signal::TimeHistory noise_drive(int channels, double rate, Eigen::Index samples, double rms_m,
                                       double cutoff_hz, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal;
  signal::TimeHistory d(signal::numbered_channels(channels, "m", "ACT"), rate, samples);
  const double a = std::exp(-2 * std::numbers::pi * cutoff_hz / rate);
  for (int c = 0; c < channels; ++c) {
    auto col = d.channel(c);
    for (Eigen::Index t = 0; t < samples; ++t) col(t) = normal(rng);
    for (int pass = 0; pass < 2; ++pass) {
      double y = 0;
      for (Eigen::Index t = 0; t < samples; ++t) col(t) = y = a * y + (1 - a) * col(t);
      y = 0;
      for (Eigen::Index t = samples - 1; t >= 0; --t) col(t) = y = a * y + (1 - a) * col(t);
    }
    const Eigen::Index taper = std::min<Eigen::Index>(samples / 4, static_cast<Eigen::Index>(0.25 * rate));
    for (Eigen::Index t = 0; t < taper; ++t) {
      const double w = 0.5 - 0.5 * std::cos(std::numbers::pi * static_cast<double>(t) / static_cast<double>(taper));
      col(t) *= w;
      col(samples - 1 - t) *= w;
    }
    const double rms = std::sqrt(col.squaredNorm() / static_cast<double>(samples));
    col *= rms_m / rms;
  }
  return d;
}

}  // namespace rigdrive::sim::test
