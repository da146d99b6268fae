// The campaign's warning before it iterates: a response drowned in noise inside the control band
// is named with its band; the same noise outside the band, or a clean run, says nothing.
#include "campaign/coherence_warning.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>

using namespace rigdrive;

namespace {
struct NoiseRun {
  signal::TimeHistory drive, response;
};
NoiseRun noise_run(bool drowned) {
  const double fs = 100.0;
  const Eigen::Index l = 16384;
  std::mt19937 gen(3);
  std::normal_distribution<double> g;
  NoiseRun r{signal::TimeHistory(signal::numbered_channels(2, "m", "DRIVE"), fs, l),
        signal::TimeHistory({{"LEFT_AZ", "m/s^2"}, {"RIGHT_AZ", "m/s^2"}}, fs, l)};
  for (Eigen::Index k = 0; k < l; ++k) r.drive(k, 0) = g(gen), r.drive(k, 1) = g(gen);
  r.response.data() = r.drive.data();
  if (drowned) {
    for (int s = 0; s <= 100; ++s) {  // sines every 0.1 Hz from 20 to 30 Hz
      const double f = 20.0 + 0.1 * s, ph = 0.37 * s * s;
      for (Eigen::Index k = 0; k < l; ++k) r.response(k, 1) += 3.0 * std::sin(2.0 * std::numbers::pi * f * static_cast<double>(k) / fs + ph);
    }
  }
  return r;
}
}  // namespace

TEST(CoherenceWarning, NamesTheChannelAndBandInsideTheControlBand) {
  const NoiseRun bad = noise_run(true);
  const auto w = campaign::coherence_warnings(campaign::noise_coherence(bad.drive, bad.response, 512), bad.response, 0.5, 45.0);
  ASSERT_EQ(w.size(), 1u);
  EXPECT_NE(w[0].find("coherence of RIGHT_AZ below 0.8 at"), std::string::npos) << w[0];
  double lo = 0.0, hi = 0.0;
  ASSERT_EQ(std::sscanf(w[0].c_str() + w[0].find(" at ") + 4, "%lf-%lf Hz", &lo, &hi), 2) << w[0];
  EXPECT_NEAR(lo, 20.0, 1.0) << w[0];
  EXPECT_NEAR(hi, 30.0, 1.0) << w[0];
  // The same noise above the control band, and a clean run, give no warning.
  EXPECT_TRUE(campaign::coherence_warnings(campaign::noise_coherence(bad.drive, bad.response, 512), bad.response, 0.5, 15.0).empty());
  const NoiseRun good = noise_run(false);
  EXPECT_TRUE(campaign::coherence_warnings(campaign::noise_coherence(good.drive, good.response, 512), good.response, 0.5, 45.0).empty());
}
