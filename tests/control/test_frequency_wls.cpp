// The step solved per frequency through H (control/frequency_wls.hpp), checked against
// computations in the time domain: H applied by bins is H's convolution, one step on a linear
// plant (more responses than drives, so the error has a floor) reaches the weighted
// least-squares floor a dense solve finds, and the trust test adds ridge after a play that gave
// less than H promised and removes it after one that gave what it promised.

#include "rigdrive/control/frequency_wls.hpp"
#include "rigdrive/signal/filter.hpp"

#include <gtest/gtest.h>

#include <random>

using namespace rigdrive;
using signal::TimeHistory;

namespace {

constexpr double kRate = 200.0;
constexpr int kResponses = 3, kDrives = 2, kLags = 12;

// A random causal MIMO FIR, responses x drives at lags 0..kLags-1, decaying.
std::vector<Eigen::MatrixXd> random_taps(unsigned seed) {
  std::mt19937 gen(seed);
  std::normal_distribution<double> g;
  std::vector<Eigen::MatrixXd> taps;
  for (int k = 0; k < kLags; ++k) {
    Eigen::MatrixXd t(kResponses, kDrives);
    for (Eigen::Index i = 0; i < t.size(); ++i) t.data()[i] = g(gen) * std::exp(-0.3 * k);
    taps.push_back(t);
  }
  return taps;
}

// The convolution written out, independent of InverseFir::apply.
Eigen::MatrixXd convolve(const std::vector<Eigen::MatrixXd>& taps, const Eigen::MatrixXd& u, double gain = 1.0) {
  Eigen::MatrixXd y = Eigen::MatrixXd::Zero(u.rows(), taps.front().rows());
  for (Eigen::Index t = 0; t < u.rows(); ++t) {
    for (std::size_t k = 0; k < taps.size() && static_cast<Eigen::Index>(k) <= t; ++k) {
      y.row(t) += gain * (taps[k] * u.row(t - static_cast<Eigen::Index>(k)).transpose()).transpose();
    }
  }
  return y;
}

// Band-limited noise (5-40 Hz), faded in and out over 0.25 s so that the record's edges are quiet.
Eigen::MatrixXd band_noise(Eigen::Index n, Eigen::Index channels, unsigned seed) {
  std::mt19937 gen(seed);
  std::normal_distribution<double> g;
  Eigen::MatrixXd x(n, channels);
  for (Eigen::Index i = 0; i < x.size(); ++i) x.data()[i] = g(gen);
  x = signal::band_pass(x, kRate, {.f_low_hz = 5.0, .f_high_hz = 40.0, .transition_hz = 2.0});
  const Eigen::Index fade = static_cast<Eigen::Index>(0.25 * kRate);
  for (Eigen::Index t = 0; t < fade; ++t) {
    const double w = 0.5 - 0.5 * std::cos(3.141592653589793 * static_cast<double>(t) / static_cast<double>(fade));
    x.row(t) *= w;
    x.row(n - 1 - t) *= w;
  }
  return x;
}

TimeHistory history(Eigen::MatrixXd x) {
  std::vector<signal::ChannelInfo> ch(static_cast<std::size_t>(x.cols()), {"CH", "m"});
  return TimeHistory(std::move(ch), kRate, std::move(x));
}

double weighted(const Eigen::MatrixXd& r, const Eigen::VectorXd& w) {
  return (r.colwise().squaredNorm().transpose().array() * w.array()).sum();
}

}  // namespace

TEST(FrequencyWls, HAppliedByBinsIsTheConvolution) {
  const auto taps = random_taps(3);
  const sysid::InverseFir h(0, taps, kRate);
  std::mt19937 gen(5);
  std::normal_distribution<double> g;
  const Eigen::Index n = 300, pad = 40;
  Eigen::MatrixXd du(n, kDrives);
  for (Eigen::Index i = 0; i < du.size(); ++i) du.data()[i] = g(gen);
  const Eigen::MatrixXd direct = convolve(taps, du);
  // Long enough for no wrap-round: the bins equal the convolution to rounding.
  const control::ForwardSpectrum enough(h, n + 2 * pad);
  EXPECT_LT((enough.apply(du, pad) - direct).norm(), 1e-12 * direct.norm());
  // Too little room (H's tail wraps round onto the record's start): the check would see it.
  const control::ForwardSpectrum wraps(h, n + 2);
  EXPECT_GT((wraps.apply(du, 2) - direct).norm(), 1e-3 * direct.norm());
}

TEST(FrequencyWls, OneStepOnALinearPlantReachesTheWeightedLeastSquaresFloor) {
  const auto taps = random_taps(7);
  const sysid::InverseFir h(0, taps, kRate);
  const Eigen::Index n = 400;
  // Reachable part H u* plus what no drive reaches (3 responses, 2 drives).
  const Eigen::MatrixXd desired = convolve(taps, band_noise(n, kDrives, 11)) + 1.5 * band_noise(n, kResponses, 12);
  control::FrequencyWlsOptions o;
  o.lambda = o.lambda_min = 1e-9;
  o.adapt = false;
  o.f_low_hz = 0.5;
  o.f_high_hz = 60.0;
  control::FrequencyWls fw(h, [](const TimeHistory& a) { return history(Eigen::MatrixXd::Zero(a.samples(), kDrives)); }, o);
  const TimeHistory rest = history(Eigen::MatrixXd::Zero(n, kDrives)), quiet = history(Eigen::MatrixXd::Zero(n, kResponses));
  const Eigen::MatrixXd du = fw.propose(history(desired), rest, quiet).data();

  // From rest every m_i is 1, so W = 1 / rms(a_i)^2: the weighted least squares over the whole
  // record's drive samples, solved densely in the time domain.
  Eigen::VectorXd w(kResponses);
  for (int i = 0; i < kResponses; ++i) w[i] = static_cast<double>(n) / desired.col(i).squaredNorm();
  Eigen::MatrixXd A(n * kResponses, n * kDrives);
  for (int j = 0; j < kDrives; ++j) {
    for (Eigen::Index t = 0; t < n; ++t) {
      Eigen::MatrixXd unit = Eigen::MatrixXd::Zero(n, kDrives);
      unit(t, j) = 1.0;
      const Eigen::MatrixXd col = convolve(taps, unit);
      for (int i = 0; i < kResponses; ++i) A.block(i * n, j * n + t, n, 1) = std::sqrt(w[i]) * col.col(i);
    }
  }
  Eigen::VectorXd b(n * kResponses);
  for (int i = 0; i < kResponses; ++i) b.segment(i * n, n) = std::sqrt(w[i]) * desired.col(i);
  const Eigen::VectorXd x = A.colPivHouseholderQr().solve(b);
  const double floor = (b - A * x).squaredNorm(), start = b.squaredNorm();
  const double reached = weighted(desired - convolve(taps, du), w);
  ASSERT_GT(floor, 0.05 * start);  // a real floor, not an error the drive cancels
  EXPECT_GE(reached, floor * (1 - 1e-9));
  EXPECT_LT(reached, 1.001 * floor) << "floor " << floor << " reached " << reached << " start " << start;
}

TEST(FrequencyWls, TheTrustTestAddsRidgeWhenThePlayGaveLessThanPromisedAndRemovesItWhenItGaveIt) {
  const auto taps = random_taps(9);
  const sysid::InverseFir h(0, taps, kRate);
  const Eigen::Index n = 400;
  const Eigen::MatrixXd desired = convolve(taps, band_noise(n, kDrives, 21)) + 0.1 * band_noise(n, kResponses, 22);
  auto after_one_play = [&](double plant_gain, bool trust_first) {
    control::FrequencyWlsOptions o;
    o.lambda = 0.1;
    o.lambda_min = 1e-4;
    o.trust_first = trust_first;
    // The first drive: the least-squares answer's drive, as a good Hinv would give.
    const Eigen::MatrixXd u0 = band_noise(n, kDrives, 21);
    control::FrequencyWls fw(h, [&](const TimeHistory&) { return history(u0); }, o);
    const TimeHistory c0 = fw.first_drive(history(desired));
    const TimeHistory y0 = history(convolve(taps, c0.data(), plant_gain));
    fw.observe(c0, y0);
    const double after_first = fw.lambda();
    // Then one proposal from rest, played on the same plant.
    const TimeHistory rest = history(Eigen::MatrixXd::Zero(n, kDrives)), quiet = history(Eigen::MatrixXd::Zero(n, kResponses));
    const TimeHistory c1 = fw.propose(history(desired), rest, quiet);
    fw.observe(c1, history(convolve(taps, c1.data(), plant_gain)));
    return std::pair{after_first, fw.lambda()};
  };
  // The plant is H: each play gives what H promised; less ridge each time.
  const auto [exact_first, exact] = after_one_play(1.0, true);
  EXPECT_DOUBLE_EQ(exact_first, 0.1 / 4);
  EXPECT_DOUBLE_EQ(exact, 0.1 / 16);
  // A plant at a tenth of H's gain gives about a fifth of the decrease promised: more ridge.
  const auto [weak_first, weak] = after_one_play(0.1, true);
  EXPECT_DOUBLE_EQ(weak_first, 0.1 * 4);
  EXPECT_DOUBLE_EQ(weak, 0.1 * 16);
  // Without the test on the first play, only the proposal's play moves lambda.
  const auto [untested_first, untested] = after_one_play(0.1, false);
  EXPECT_DOUBLE_EQ(untested_first, 0.1);
  EXPECT_DOUBLE_EQ(untested, 0.1 * 4);
}
