#include "rigdrive/signal/excitation.hpp"
#include "rigdrive/signal/filter.hpp"
#include "rigdrive/signal/psd.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <numbers>

using namespace rigdrive::signal;

namespace {
Eigen::MatrixXd sines(Eigen::Index n, double fs, std::initializer_list<double> freqs) {
  Eigen::MatrixXd x = Eigen::MatrixXd::Zero(n, 1);
  for (double f : freqs) {
    for (Eigen::Index i = 0; i < n; ++i) x(i, 0) += std::sin(2.0 * std::numbers::pi * f * static_cast<double>(i) / fs);
  }
  return x;
}

Eigen::VectorXd run_scipy_resample(const Eigen::VectorXd& x, Eigen::Index num) {
  const std::string dir = ::testing::TempDir();
  const std::string in = dir + "/resample_in.f64", out = dir + "/resample_out.f64";
  std::ofstream(in, std::ios::binary).write(reinterpret_cast<const char*>(x.data()), static_cast<std::streamsize>(x.size() * 8));
  const std::string cmd = std::string(RIGDRIVE_SYSTEM_PYTHON) + " " + RIGDRIVE_TEST_SCRIPTS_DIR + "/resample_reference.py " +
                          in + " " + out + " " + std::to_string(num);
  EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
  Eigen::VectorXd y(num);
  std::ifstream(out, std::ios::binary).read(reinterpret_cast<char*>(y.data()), static_cast<std::streamsize>(num * 8));
  return y;
}
}  // namespace

TEST(BandPass, KeepsTheBandAndRemovesTheRest) {
  const double fs = 204.8;
  const Eigen::MatrixXd x = sines(8192, fs, {0.1, 10.0, 80.0});
  const Eigen::MatrixXd inband = sines(8192, fs, {10.0});
  const Eigen::MatrixXd y = band_pass(x, fs, {.f_low_hz = 1.0, .f_high_hz = 50.0, .transition_hz = 0.5});
  // Away from the ends the 10 Hz sine alone is left.
  const Eigen::Index a = 1000, len = 6000;
  EXPECT_LT((y.middleRows(a, len) - inband.middleRows(a, len)).cwiseAbs().maxCoeff(), 0.02);
  EXPECT_DOUBLE_EQ(band_pass_gain({.f_low_hz = 1.0, .f_high_hz = 50.0, .transition_hz = 0.5}, 1.0), 0.5);
  EXPECT_DOUBLE_EQ(band_pass_gain({.f_low_hz = 1.0, .f_high_hz = 50.0, .transition_hz = 0.5}, 0.7), 0.0);
  EXPECT_THROW(band_pass(x, fs, {.f_low_hz = 5.0, .f_high_hz = 2.0}), std::invalid_argument);
}

TEST(Resample, MatchesScipyUpAndDown) {
  ExcitationSpec spec;
  spec.channels = 1;
  spec.sample_rate_hz = 250.0;
  spec.duration_s = 8.0;
  spec.f_high_hz = 60.0;
  const TimeHistory th = generate_excitation(spec);  // 2000 samples at 250 Hz
  for (double rate : {204.8, 409.6, 100.0}) {
    const TimeHistory r = resample(th, rate);
    const Eigen::VectorXd ref = run_scipy_resample(th.channel(0), r.samples());
    EXPECT_EQ(r.sample_rate(), rate);
    EXPECT_LT((r.channel(0) - ref).norm() / ref.norm(), 1e-10) << "rate " << rate;
  }
  EXPECT_THROW(resample(th, 0.0), std::invalid_argument);
}
