#include "rigdrive/signal/metrics.hpp"
#include "rigdrive/signal/psd.hpp"
#include "rigdrive/signal/time_history.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

using namespace rigdrive::signal;

TEST(TimeHistory, ShapeNamesAndSegments) {
  TimeHistory th(numbered_channels(3, "m"), 204.8, 2048);
  EXPECT_EQ(th.channels(), 3);
  EXPECT_EQ(th.samples(), 2048);
  EXPECT_DOUBLE_EQ(th.duration(), 10.0);
  EXPECT_EQ(th.info(2).name, "CH3");
  EXPECT_EQ(th.find_channel("CH2"), 1);
  EXPECT_EQ(th.find_channel("nope"), -1);
  th(5, 1) = 7.0;
  const TimeHistory seg = th.segment(4, 10);
  EXPECT_EQ(seg.samples(), 10);
  EXPECT_EQ(seg(1, 1), 7.0);
  const TimeHistory sel = th.select_channels({1});
  EXPECT_EQ(sel.channels(), 1);
  EXPECT_EQ(sel(5, 0), 7.0);
  EXPECT_THROW(th.segment(2040, 10), std::out_of_range);
  EXPECT_THROW(th.select_channels({3}), std::out_of_range);
  EXPECT_THROW(TimeHistory(numbered_channels(2), 0.0, 10), std::invalid_argument);
  EXPECT_THROW(TimeHistory(numbered_channels(2), 100.0, Eigen::MatrixXd::Zero(5, 3)), std::invalid_argument);
}

TEST(Metrics, RmsOfSineIsAmplitudeOverRootTwo) {
  const Eigen::Index n = 4096;
  Eigen::MatrixXd x(n, 2);
  for (Eigen::Index i = 0; i < n; ++i) {
    x(i, 0) = 3.0 * std::sin(2.0 * std::numbers::pi * 8.0 * static_cast<double>(i) / static_cast<double>(n));
    x(i, 1) = -2.0;
  }
  const Eigen::VectorXd r = rms(x);
  EXPECT_NEAR(r[0], 3.0 / std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(r[1], 2.0, 1e-12);
}

TEST(Metrics, RmsErrorRatioIsEquationEight) {
  Eigen::MatrixXd a(4, 2), b(4, 2);
  a << 1, 2, -1, 2, 1, 2, -1, 2;
  b << 1.5, 2, -0.5, 2, 1.5, 2, -0.5, 2;
  const Eigen::VectorXd m = rms_error_ratio(a, b);
  EXPECT_NEAR(m[0], 0.5, 1e-15);  // error 0.5 everywhere, RMS(a) = 1
  EXPECT_NEAR(m[1], 0.0, 1e-15);
  const Eigen::VectorXd mse = mean_squared_error(a, b);
  EXPECT_NEAR(mse[0], 0.25, 1e-15);
  Eigen::MatrixXd zero = Eigen::MatrixXd::Zero(4, 1);
  EXPECT_TRUE(std::isinf(rms_error_ratio(zero, Eigen::MatrixXd::Ones(4, 1))[0]));
  EXPECT_EQ(rms_error_ratio(zero, zero)[0], 0.0);
  EXPECT_THROW(rms_error_ratio(a, Eigen::MatrixXd::Zero(3, 2)), std::invalid_argument);
}

TEST(Welch, WhiteNoiseIsFlatAtVarianceOverHalfRate) {
  std::mt19937_64 rng(1);
  std::normal_distribution<double> g(0.0, 2.0);
  const double fs = 200.0;
  Eigen::MatrixXd x(200000, 1);
  for (Eigen::Index i = 0; i < x.rows(); ++i) x(i, 0) = g(rng);
  const Spectrum s = welch_psd(x, fs, {.segment_length = 256, .overlap = 0.5, .window = WindowKind::Hann});
  ASSERT_EQ(s.frequency_hz.size(), 129);
  EXPECT_DOUBLE_EQ(s.frequency_hz[128], 100.0);
  // One-sided density of white noise of variance 4 is 2 * 4 / fs.
  const double expected = 2.0 * 4.0 / fs;
  const double mean_inner = s.psd.col(0).segment(1, 127).mean();
  EXPECT_NEAR(mean_inner / expected, 1.0, 0.02);
  // Parseval: integral of the PSD is the variance.
  const double df = s.frequency_hz[1];
  EXPECT_NEAR(s.psd.col(0).sum() * df / 4.0, 1.0, 0.03);
}

TEST(Welch, SineAppearsAtItsFrequency) {
  const double fs = 204.8;
  Eigen::MatrixXd x(8192, 1);
  for (Eigen::Index i = 0; i < x.rows(); ++i) x(i, 0) = std::sin(2.0 * std::numbers::pi * 12.8 * static_cast<double>(i) / fs);
  const Spectrum s = welch_psd(x, fs, {.segment_length = 1024});
  Eigen::Index peak = 0;
  s.psd.col(0).maxCoeff(&peak);
  EXPECT_NEAR(s.frequency_hz[peak], 12.8, 0.2);
  EXPECT_THROW(welch_psd(x, fs, {.segment_length = 1024, .overlap = 1.0}), std::invalid_argument);
}
