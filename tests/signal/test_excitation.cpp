#include "rigdrive/signal/excitation.hpp"
#include "rigdrive/signal/metrics.hpp"
#include "rigdrive/signal/psd.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <vector>

using namespace rigdrive::signal;

namespace {
ExcitationSpec paper_like() {
  ExcitationSpec s;
  s.channels = 2;
  s.sample_rate_hz = 204.8;
  s.duration_s = 300.0;
  s.f_low_hz = 0.5;
  s.f_high_hz = 50.0;
  s.seed = 7;
  return s;
}

double median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}
}  // namespace

TEST(Excitation, SameSeedSameDriveOtherSeedOtherDrive) {
  ExcitationSpec s = paper_like();
  s.duration_s = 20.0;
  const TimeHistory a = generate_excitation(s);
  const TimeHistory b = generate_excitation(s);
  EXPECT_EQ(a.samples(), 4096);
  EXPECT_TRUE((a.data().array() == b.data().array()).all());
  s.seed = 8;
  const TimeHistory c = generate_excitation(s);
  EXPECT_GT((a.data() - c.data()).norm(), 0.1 * a.data().norm());
}

TEST(Excitation, PsdIsFlatInsideTheBandAndDownOutside) {
  ExcitationSpec s = paper_like();
  s.start_level = s.end_level = 0.01;  // stationary, so the spectrum is the shape alone
  const TimeHistory th = generate_excitation(s);
  const Spectrum sp = welch_psd(th, {.segment_length = 1024, .overlap = 0.5});
  for (Eigen::Index c = 0; c < th.channels(); ++c) {
    std::vector<double> inside;
    double outside_max = 0.0;
    for (Eigen::Index k = 0; k < sp.frequency_hz.size(); ++k) {
      const double f = sp.frequency_hz[k];
      if (f >= 1.0 && f <= 49.0) inside.push_back(sp.psd(k, c));
      if (f >= 52.0) outside_max = std::max(outside_max, sp.psd(k, c));
    }
    const double mid = median(inside);
    for (double p : inside) {
      EXPECT_LT(std::abs(10.0 * std::log10(p / mid)), 1.5) << "channel " << c;  // flat within 1.5 dB
    }
    EXPECT_LT(outside_max / mid, 1e-3) << "channel " << c;  // 30 dB down outside the band
  }
}

TEST(Excitation, ChannelsAreUncorrelated) {
  const TimeHistory th = generate_excitation(paper_like());
  const Eigen::VectorXd x = th.channel(0), y = th.channel(1);
  const double norm = x.norm() * y.norm();
  double worst = 0.0;
  for (Eigen::Index lag = -100; lag <= 100; ++lag) {
    const Eigen::Index n = th.samples() - std::abs(lag);
    const double r = lag >= 0 ? x.head(n).dot(y.tail(n)) : x.tail(n).dot(y.head(n));
    worst = std::max(worst, std::abs(r) / norm);
  }
  EXPECT_LT(worst, 0.05);
}

TEST(Excitation, EnvelopeFollowsTheRampAndEndsAtRest) {
  const ExcitationSpec s = paper_like();
  const TimeHistory th = generate_excitation(s);
  const Eigen::Index window = 6144;  // 30 s
  for (Eigen::Index w = 1; w < 9; ++w) {  // skip the first and last window (tapers)
    const Eigen::Index first = w * window;
    const double t_mid = static_cast<double>(first + window / 2) / static_cast<double>(th.samples() - 1);
    const double expected_rms = (s.start_level + t_mid * (s.end_level - s.start_level)) / 3.0;
    const Eigen::VectorXd r = rms(th.data().middleRows(first, window));
    for (Eigen::Index c = 0; c < r.size(); ++c) EXPECT_NEAR(r[c] / expected_rms, 1.0, 0.1) << "window " << w;
  }
  EXPECT_EQ(th(0, 0), 0.0);
  EXPECT_LT(std::abs(th(th.samples() - 1, 1)), 1e-6);
  // The taper is gradual: no step between neighbouring samples near the start.
  EXPECT_LT(th.data().topRows(50).cwiseAbs().maxCoeff(), 0.2 * s.start_level);
}

TEST(Excitation, VelocityShapeFallsAsOneOverFSquaredAboveTheCorner) {
  ExcitationSpec s = paper_like();
  s.shape = ExcitationShape::FlatVelocity;
  s.corner_hz = 5.0;
  s.start_level = s.end_level = 0.01;
  const TimeHistory th = generate_excitation(s);
  const Spectrum sp = welch_psd(th, {.segment_length = 1024});
  auto band_mean = [&](double f0, double f1) {
    double sum = 0.0;
    int n = 0;
    for (Eigen::Index k = 0; k < sp.frequency_hz.size(); ++k) {
      if (sp.frequency_hz[k] >= f0 && sp.frequency_hz[k] <= f1) {
        sum += sp.psd(k, 0);
        ++n;
      }
    }
    return sum / n;
  };
  EXPECT_NEAR(band_mean(9.5, 10.5) / band_mean(19.5, 20.5), 4.0, 0.4);
  EXPECT_NEAR(band_mean(1.0, 2.0) / band_mean(3.0, 4.0), 1.0, 0.1);
}

TEST(Excitation, UserPsdTableIsFollowed) {
  ExcitationSpec s = paper_like();
  s.shape = ExcitationShape::UserPsd;
  s.user_psd = {{0.5, 1.0}, {10.0, 1.0}, {20.0, 0.01}, {50.0, 0.01}};
  EXPECT_DOUBLE_EQ(excitation_shape(s, 5.0), 1.0);
  EXPECT_NEAR(excitation_shape(s, std::sqrt(200.0)), 0.1, 1e-12);  // log-log midpoint
  EXPECT_DOUBLE_EQ(excitation_shape(s, 60.0), 0.0);
}

TEST(Excitation, BadSpecsAreRefusedWithTheReason) {
  ExcitationSpec s = paper_like();
  s.f_high_hz = 120.0;
  try {
    validate(s);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("Nyquist"), std::string::npos);
  }
  s = paper_like();
  s.channels = 0;
  EXPECT_THROW(validate(s), std::invalid_argument);
  s = paper_like();
  s.shape = ExcitationShape::UserPsd;
  EXPECT_THROW(validate(s), std::invalid_argument);
  s = paper_like();
  s.names = {"only one"};
  EXPECT_THROW(validate(s), std::invalid_argument);
  EXPECT_THROW(parse_excitation_shape("pink"), std::invalid_argument);
}

TEST(Excitation, PsdTableFileErrorsNameTheLine) {
  const std::string path = ::testing::TempDir() + "/psd_table.txt";
  {
    std::ofstream out(path);
    out << "# f psd\n0.5, 1\n\n10 1\n20 oops\n";
  }
  try {
    read_psd_table(path);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(":5:"), std::string::npos) << e.what();
  }
  {
    std::ofstream out(path);
    out << "0.5 1\n50 2\n";
  }
  EXPECT_EQ(read_psd_table(path).size(), 2u);
}
