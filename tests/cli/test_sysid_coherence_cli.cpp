// `rigdrive sysid` names the bands where the noise run's coherence is low: a response drowned in
// noise between 30 and 40 Hz on purpose is listed there and only there, the clean one not at all.

#include "rigdrive/io/csv.hpp"
#include "rigdrive/signal/time_history.hpp"

#include "run_program.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>
#include <string>

TEST(SysidCoherenceCli, ListsTheBandWhereAResponseWasDrownedInNoise) {
  const double fs = 100.0;
  const Eigen::Index l = 20000;
  std::mt19937 gen(5);
  std::normal_distribution<double> g;
  std::uniform_real_distribution<double> phase(0.0, 2.0 * std::numbers::pi);
  rigdrive::signal::TimeHistory drive(rigdrive::signal::numbered_channels(2, "m", "DRIVE"), fs, l);
  rigdrive::signal::TimeHistory response({{"CLEAN", "m/s^2"}, {"NOISY", "m/s^2"}}, fs, l);
  for (Eigen::Index k = 0; k < l; ++k) drive(k, 0) = g(gen), drive(k, 1) = g(gen);
  for (Eigen::Index k = 0; k < l; ++k) {
    for (Eigen::Index j = 0; j < 2; ++j) response(k, j) = drive(k, j) + (k ? 0.5 * drive(k - 1, 1 - j) : 0.0);
  }
  // Sines every 0.05 Hz from 30 to 40 Hz, random phases: 200 of them, 4 in RMS each.
  for (int s = 0; s <= 200; ++s) {
    const double f = 30.0 + 0.05 * s, ph = phase(gen);
    for (Eigen::Index k = 0; k < l; ++k) response(k, 1) += 4.0 * std::sin(2.0 * std::numbers::pi * f * static_cast<double>(k) / fs + ph);
  }
  const std::string dir = ::testing::TempDir();
  const std::string d = dir + "/coh_cli_drive.csv", r = dir + "/coh_cli_resp.csv", out = dir + "/coh_cli.mat";
  rigdrive::io::write_csv(d, drive);
  rigdrive::io::write_csv(r, response);
  const auto run = rigdrive::test::run_program(std::string(RIGDRIVE_BINARY_DIR) + "/bin/rigdrive sysid --drive " + d +
                                               " --response " + r + " --kmin -5 --kmax 10 --segment 256 -o " + out);
  ASSERT_EQ(run.status, 0) << run.output;
  EXPECT_NE(run.output.find("below 0.8 in 0.1-50 Hz"), std::string::npos) << run.output;
  const auto clean = run.output.find("  CLEAN"), noisy = run.output.find("  NOISY");
  ASSERT_NE(clean, std::string::npos) << run.output;
  ASSERT_NE(noisy, std::string::npos) << run.output;
  const std::string clean_line = run.output.substr(clean, run.output.find('\n', clean) - clean);
  const std::string noisy_line = run.output.substr(noisy, run.output.find('\n', noisy) - noisy);
  EXPECT_NE(clean_line.find("none"), std::string::npos) << clean_line;
  double lo = 0.0, hi = 0.0, min = 1.0;
  ASSERT_EQ(std::sscanf(noisy_line.c_str(), " NOISY %lf-%lf Hz (min %lf)", &lo, &hi, &min), 3) << noisy_line;
  // The Hann window leaks the noise a few 0.39 Hz lines beyond its band.
  EXPECT_NEAR(lo, 30.0, 1.5) << noisy_line;
  EXPECT_NEAR(hi, 40.0, 1.5) << noisy_line;
  EXPECT_LT(min, 0.2) << noisy_line;
  EXPECT_EQ(noisy_line.find(','), std::string::npos) << "one band only: " << noisy_line;
  // A threshold outside (0, 1] is refused.
  const auto bad = rigdrive::test::run_program(std::string(RIGDRIVE_BINARY_DIR) + "/bin/rigdrive sysid --drive " + d +
                                               " --response " + r + " --kmin -5 --kmax 10 --coherence-threshold 1.5 -o " + out);
  EXPECT_NE(bad.status, 0);
  EXPECT_NE(bad.output.find("coherence threshold must lie in (0, 1]"), std::string::npos) << bad.output;
}
