// What the inverse FIR must do on known rigs: invert a minimum-phase plant, need its acausal part
// for a mixed-phase one, and let the regularizers do what the paper says they do.

#include "plants.hpp"

#include "rigdrive/signal/metrics.hpp"
#include "rigdrive/sysid/identify.hpp"

#include <gtest/gtest.h>

#include <complex>

using namespace rigdrive;
using namespace rigdrive::sysid;
using namespace rigdrive::sysid::testing;

namespace {

const Eigen::Matrix2d kMixing = (Eigen::Matrix2d() << 1.0, 0.3, -0.2, 0.8).finished();

// Noise run of a plant: white drive, quiet at the end so the record holds the whole response.
struct NoiseRun {
  Eigen::MatrixXd drive, response;
};
NoiseRun noise_run(const std::vector<Eigen::MatrixXd>& plant, Eigen::Index samples, unsigned seed,
                   double band = 0.0, double noise = 0.0) {
  NoiseRun run;
  run.drive = white_noise(samples, plant.front().cols(), seed);
  if (band > 0.0) run.drive = low_pass(run.drive, band);
  quiet_end(run.drive, 100);
  run.response = run_plant(plant, run.drive);
  if (noise > 0.0) {
    const Eigen::VectorXd s = signal::rms(run.response);
    run.response += white_noise(samples, run.response.cols(), seed + 1) * s.asDiagonal() * noise;
  }
  return run;
}

// A desired response the rig can follow: band-limited, at rest at both ends.
Eigen::MatrixXd desired_response(Eigen::Index samples, Eigen::Index channels, unsigned seed) {
  Eigen::MatrixXd a = low_pass(white_noise(samples, channels, seed), 0.15);
  a.topRows(100).setZero();
  quiet_end(a, 100);
  return a;
}

Identification fit(const NoiseRun& run, int kmin, int kmax, RegularizerKind kind = RegularizerKind::None,
                   double gamma = 0.0, Regularizer reg = {}) {
  IdentifyOptions o;
  o.kmin = kmin;
  o.kmax = kmax;
  o.regularizer = reg;
  o.regularizer.kind = kind;
  o.gamma = gamma;
  return identify_inverse_fir(history(run.drive), history(run.response), o);
}

// Energy of all impulse responses at lags with |k| > from, over their total energy.
double tail_fraction(const InverseFir& h, int from) {
  double tail = 0.0, total = 0.0;
  for (int k = h.kmin(); k <= h.kmax(); ++k) {
    const double e = h.tap(k).squaredNorm();
    total += e;
    if (std::abs(k) > from) tail += e;
  }
  return tail / total;
}

// Energy of the frequency responses outside [f_low, f_up] (Hz) over their total, on a fine grid.
double out_of_band_fraction(const InverseFir& h, double f_low, double f_up) {
  double out = 0.0, total = 0.0;
  const int lines = 2048;
  for (int q = 0; q <= lines; ++q) {
    const double f = 0.5 * h.sample_rate() * q / lines;
    const double th = 2.0 * std::numbers::pi * f / h.sample_rate();
    Eigen::MatrixXcd resp = Eigen::MatrixXcd::Zero(h.drives(), h.responses());
    for (int k = h.kmin(); k <= h.kmax(); ++k) resp += h.tap(k).cast<std::complex<double>>() * std::polar(1.0, -th * k);
    const double e = resp.squaredNorm();
    total += e;
    if (f < f_low || f > f_up) out += e;
  }
  return out / total;
}

}  // namespace

TEST(InverseFirBehaviour, MinimumPhasePlantIsInverted) {
  const auto plant = diagonal_plant({1.0, -0.6, 0.2}, {1.0, 0.5}, kMixing);
  const NoiseRun run = noise_run(plant, 6000, 1);
  const Identification id = fit(run, 0, 60);
  EXPECT_LT(id.fit.train_error_ratio.maxCoeff(), 1e-8);
  const Eigen::MatrixXd a = desired_response(3000, 2, 7);
  const Eigen::MatrixXd achieved = run_plant(plant, id.model.apply(a));
  const Eigen::VectorXd m = signal::rms_error_ratio(a, achieved);
  EXPECT_LT(m.maxCoeff(), 1e-6) << m.transpose();
}

TEST(InverseFirBehaviour, MixedPhasePlantNeedsTheAcausalPart) {
  // d1 has zeros at 2 and 0.5: its stable inverse runs backwards in time.
  const auto plant = diagonal_plant({1.0, -2.5, 1.0}, {1.0, 0.5}, kMixing);
  const NoiseRun run = noise_run(plant, 6000, 2);
  const Identification causal = fit(run, 0, 60);
  const Identification acausal = fit(run, -30, 30);  // the same 61 taps, half of them ahead
  EXPECT_GT(causal.fit.train_error_ratio[0], 0.3) << "a causal inverse cannot follow a zero outside the circle";
  EXPECT_LT(acausal.fit.train_error_ratio.maxCoeff(), 1e-6);
  const Eigen::MatrixXd a = desired_response(3000, 2, 8);
  const Eigen::VectorXd m_acausal = signal::rms_error_ratio(a, run_plant(plant, acausal.model.apply(a)));
  const Eigen::VectorXd m_causal = signal::rms_error_ratio(a, run_plant(plant, causal.model.apply(a)));
  EXPECT_LT(m_acausal.maxCoeff(), 1e-6) << m_acausal.transpose();
  EXPECT_GT(m_causal[0], 100.0 * m_acausal[0]);
}

TEST(InverseFirBehaviour, TimeDecayCostsUnderOnePercentOfFit) {
  // Noise-free record, window far longer than the inverse needs: the decay preference (paper:
  // mu = 0.1 at k_s, gamma = 1) must leave the fit within 1 % of the drive's variance.
  const auto plant = diagonal_plant({1.0, -2.5, 1.0}, {1.0, 0.5}, kMixing);
  const NoiseRun run = noise_run(plant, 6000, 3);
  Regularizer reg;
  reg.mu = 0.1;
  reg.settle_lag_ks = 60.0;
  const Identification decay = fit(run, -100, 100, RegularizerKind::TimeDecay, 1.0, reg);
  const Eigen::VectorXd r2_cost = decay.fit.train_error_ratio.array().square();
  EXPECT_LT(r2_cost.maxCoeff(), 0.01) << r2_cost.transpose();
}

TEST(InverseFirBehaviour, TimeDecayPullsTheTailsOfANoisyRecord) {
  // A band-limited excitation and 2 % sensor noise make the long window ill-posed: the plain
  // solution fills its tails with fitted noise; the decay preference pulls them in at a fit
  // cost under 1 % (the paper: 0.1209 -> 0.1218 cm).
  const auto plant = diagonal_plant({1.0, -2.5, 1.0}, {1.0, 0.5}, kMixing);
  const NoiseRun run = noise_run(plant, 12000, 4, 0.3, 0.02);
  Regularizer reg;
  reg.mu = 0.1;
  reg.settle_lag_ks = 60.0;
  const Identification plain = fit(run, -100, 100);
  const Identification decay = fit(run, -100, 100, RegularizerKind::TimeDecay, 1.0, reg);
  const double cost = decay.fit.train_mse.sum() / plain.fit.train_mse.sum() - 1.0;
  EXPECT_LT(cost, 0.01);
  EXPECT_GE(cost, 0.0) << "least squares is the optimum of the training fit";
  const double plain_tail = tail_fraction(plain.model, 50), decay_tail = tail_fraction(decay.model, 50);
  EXPECT_LT(decay_tail, 0.2 * plain_tail) << "plain " << plain_tail << " decay " << decay_tail;
}

TEST(InverseFirBehaviour, BandPreferenceRemovesOutOfBandEnergy) {
  // Excitation below 0.2 fs (20 Hz): above it the data hardly constrain the inverse. The band
  // preference 0..25 Hz must take the energy above 27 Hz away (to under a tenth) and keep the
  // fit, measured on a 2049-line grid of the frequency responses.
  const auto plant = diagonal_plant({1.0, -0.6, 0.2}, {1.0, 0.5}, kMixing);
  const NoiseRun run = noise_run(plant, 6000, 5, 0.2, 0.01);
  Regularizer reg;
  reg.f_low_hz = 0.0;
  reg.f_up_hz = 25.0;
  const Identification plain = fit(run, -40, 40);
  const Identification band = fit(run, -40, 40, RegularizerKind::Band, 10.0, reg);
  const double plain_out = out_of_band_fraction(plain.model, 0.0, 27.0);
  const double band_out = out_of_band_fraction(band.model, 0.0, 27.0);
  EXPECT_LT(band_out, 0.1 * plain_out) << "plain " << plain_out << " band " << band_out;
  // The fit it costs, as a share of each drive channel's variance (the plain fit leaves
  // ~1e-4 of it: relative to that tiny MSE any change would look large).
  const Eigen::VectorXd cost =
      band.fit.train_error_ratio.array().square() - plain.fit.train_error_ratio.array().square();
  EXPECT_LT(cost.maxCoeff(), 0.01) << cost.transpose();
}
