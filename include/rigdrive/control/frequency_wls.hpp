#pragma once
// A whole-record drive correction solved per frequency through the forward FIR H (issue 16,
// campaign strategy "frequency-wls"):
//
//   du(f) = (H(f)^H W H(f) + mu(f) I)^-1 H(f)^H W e(f),   W = diag(w_i),
//   w_i = (m_i / max m)^p / rms(a_i)^2,                     mu(f) = lambda tr(H^H W H) / drives.
//
// Hinv * e answers a different question: fitted as a regression of the drive on the response, it
// maps an error no drive can cancel (more responses than actuators, a plant that is not H) by the
// noise run's statistics, not by m_i. Here the error is weighted by the target's own scale, p > 0
// leans toward the channels that hold the max (reweighted least squares on the max), and the
// ridge is relative to each bin's gain so that it does not damp the high band, where H is small.
// lambda is adapted per play by the actual over the promised decrease (Levenberg-Marquardt's
// trust test), so one start serves a mild road (small ridge, full steps) and a rough one.
//
// H is a sysid::InverseFir whose "response" side reads the drive (limits::identify_forward_fir's
// FIR, which this part may not include): taps responses x drives at lags 0..K.

#include "rigdrive/control/iteration.hpp"
#include "rigdrive/control/strategies.hpp"
#include "rigdrive/sysid/inverse_fir.hpp"

#include <Eigen/Dense>

#include <optional>
#include <string>
#include <vector>

namespace rigdrive::control {

struct FrequencyWlsOptions {
  // The defaults: the one setting that stayed within 10 % of linear iteration on the demo's mild
  // road at every play and beat it on the corners and trailer rigs (bench_composite_iteration).
  double lambda = 1.0;  // the ridge's start, relative to each bin's weighted gain
  double power = 4.0;   // p in the weights (m_i / max m)^p / rms(a_i)^2
  double f_low_hz = 0.5, f_high_hz = 50.0;  // the band corrected; du = 0 outside (edges tapered)
  // Continuation in band: the k-th proposal fits the error only up to band_steps[k] Hz (then
  // f_high_hz), so that the slow motion, which sets where tires lift and stops hit, is right
  // before the high frequencies those events excite are chased. Empty: the whole band at once.
  std::vector<double> band_steps;
  double pad_s = 2.0;  // zeros either side of the record in the solve, beyond H's length
  // adapt: lambda x4 when a play gave under 0.25 of the decrease H promised, /4 above 0.75,
  // within [lambda_min, lambda_max].
  bool adapt = true;
  double lambda_min = 1e-3, lambda_max = 10.0;
  // The trust test on the first drive's play too, as a step from rest (u = 0, y = 0): a plant far
  // from H already there starts the first proposal with more ridge.
  bool trust_first = true;
};

// H(f) per bin of an nfft-point real FFT, responses x drives, and H applied by bins to a record
// placed `pad` samples into a zeroed buffer: the step's own bookkeeping, exposed for tests
// (equals H's time-domain convolution when nfft >= n + pad + K).
class ForwardSpectrum {
 public:
  ForwardSpectrum(const sysid::InverseFir& forward, Eigen::Index nfft);
  Eigen::Index nfft() const { return nfft_; }
  Eigen::Index bins() const { return static_cast<Eigen::Index>(h_.size()); }
  const Eigen::MatrixXcd& at(Eigen::Index bin) const { return h_[static_cast<std::size_t>(bin)]; }
  // The spectrum of each column of x (samples x channels), placed at `pad` in the buffer.
  std::vector<Eigen::VectorXcd> spectra(const Eigen::MatrixXd& x, Eigen::Index pad) const;
  // H du by bins, the record's n samples back from `pad`.
  Eigen::MatrixXd apply(const Eigen::MatrixXd& du, Eigen::Index pad) const;

 private:
  Eigen::Index nfft_;
  std::vector<Eigen::MatrixXcd> h_;
};

class FrequencyWls : public Strategy {
 public:
  // `first`: the first drive (Hinv * a, linear iteration's). Keeps a copy of `forward`.
  FrequencyWls(const sysid::InverseFir& forward, InverseFn first, FrequencyWlsOptions options = {}, Log log = {},
               std::string label = "frequency-wls");
  std::string name() const override { return label_; }
  signal::TimeHistory first_drive(const signal::TimeHistory& desired) override;
  void observe(const signal::TimeHistory& drive, const signal::TimeHistory& response) override;
  signal::TimeHistory propose(const signal::TimeHistory& desired, const signal::TimeHistory& best_drive,
                              const signal::TimeHistory& best_response) override;

  const FrequencyWlsOptions& options() const { return o_; }  // as made, band included
  double lambda() const { return lambda_; }  // the ridge the next proposal uses
  // The last trust test's actual / promised decrease (nothing before the first proposal's play).
  std::optional<double> last_ratio() const { return ratio_; }

 private:
  sysid::InverseFir h_;
  InverseFn first_;
  FrequencyWlsOptions o_;
  Log log_;
  std::string label_;
  std::size_t proposals_ = 0;
  double lambda_;
  std::optional<double> ratio_;
  struct Step {
    Eigen::MatrixXd desired, drive, error;
    Eigen::VectorXd w;
  };
  std::optional<Step> last_;  // the last proposal, for the trust test on its play
};

}  // namespace rigdrive::control
