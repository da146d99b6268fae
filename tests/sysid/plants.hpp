#pragma once
// Known linear rigs for the identification tests: causal MIMO FIR plants a = P * c, and noise.

#include "rigdrive/signal/time_history.hpp"

#include <Eigen/Core>

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

namespace rigdrive::sysid::testing {

// a(k) = sum_{i >= 0} P(i) c(k - i), c = 0 before the record (the rig starts at rest).
inline Eigen::MatrixXd run_plant(const std::vector<Eigen::MatrixXd>& p, const Eigen::MatrixXd& c) {
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(c.rows(), p.front().rows());
  for (Eigen::Index k = 0; k < c.rows(); ++k) {
    for (std::size_t i = 0; i < p.size() && static_cast<Eigen::Index>(i) <= k; ++i) {
      a.row(k) += (p[i] * c.row(k - static_cast<Eigen::Index>(i)).transpose()).transpose();
    }
  }
  return a;
}

inline Eigen::MatrixXd white_noise(Eigen::Index samples, Eigen::Index channels, unsigned seed, double sigma = 1.0) {
  std::mt19937 gen(seed);
  std::normal_distribution<double> dist(0.0, sigma);
  Eigen::MatrixXd x(samples, channels);
  for (Eigen::Index c = 0; c < channels; ++c) {
    for (Eigen::Index k = 0; k < samples; ++k) x(k, c) = dist(gen);
  }
  return x;
}

// Windowed-sinc low-pass (Hann, 2 half_width + 1 taps) at cutoff fc/fs, applied zero-phase-free
// (causal, delayed by half_width) to each column.
inline Eigen::MatrixXd low_pass(const Eigen::MatrixXd& x, double cutoff_over_fs, int half_width = 40) {
  const int taps = 2 * half_width + 1;
  Eigen::VectorXd h(taps);
  for (int i = 0; i < taps; ++i) {
    const double t = i - half_width;
    const double sinc = t == 0 ? 2.0 * cutoff_over_fs
                               : std::sin(2.0 * std::numbers::pi * cutoff_over_fs * t) / (std::numbers::pi * t);
    h[i] = sinc * 0.5 * (1.0 - std::cos(2.0 * std::numbers::pi * (i + 1) / (taps + 1)));
  }
  Eigen::MatrixXd y = Eigen::MatrixXd::Zero(x.rows(), x.cols());
  for (Eigen::Index c = 0; c < x.cols(); ++c) {
    for (Eigen::Index k = 0; k < x.rows(); ++k) {
      double s = 0.0;
      for (int i = 0; i < taps && i <= k; ++i) s += h[i] * x(k - i, c);
      y(k, c) = s;
    }
  }
  return y;
}

// The last `quiet` samples set to zero, so a short plant is back at rest when the record ends and
// the zero-padded regression is exact.
inline void quiet_end(Eigen::MatrixXd& x, Eigen::Index quiet) { x.bottomRows(quiet).setZero(); }

inline signal::TimeHistory history(const Eigen::MatrixXd& x, double fs = 100.0, const char* prefix = "CH") {
  return signal::TimeHistory(signal::numbered_channels(x.cols(), "m", prefix), fs, x);
}

// Diagonal 2x2 plant with scalar FIRs d1, d2 on the diagonal after a constant mixing M:
// P(z) = diag(d1(z), d2(z)) M, so det P has the zeros of d1 and d2.
inline std::vector<Eigen::MatrixXd> diagonal_plant(const std::vector<double>& d1, const std::vector<double>& d2,
                                                   const Eigen::Matrix2d& mixing) {
  const std::size_t len = std::max(d1.size(), d2.size());
  std::vector<Eigen::MatrixXd> p(len, Eigen::MatrixXd::Zero(2, 2));
  for (std::size_t i = 0; i < len; ++i) {
    Eigen::Matrix2d d = Eigen::Matrix2d::Zero();
    if (i < d1.size()) d(0, 0) = d1[i];
    if (i < d2.size()) d(1, 1) = d2[i];
    p[i] = d * mixing;
  }
  return p;
}

}  // namespace rigdrive::sysid::testing
