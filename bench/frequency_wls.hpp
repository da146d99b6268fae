#pragma once
// A whole-record step solved per frequency through the forward FIR H (bench strategy `fwls`):
//   du(f) = (H(f)^H W H(f) + mu(f) I)^-1 H(f)^H W e(f),   W = diag(w_i)
// with w_i = (m_i / max m)^p / rms(a_i)^2. Hinv * e answers a different question: fitted as a
// regression of the drive on the response, it maps an error that no drive can cancel (8
// responses, 4 actuators, a plant that is not H) by the noise run's statistics, not by m_i.
// Here the error is weighted by the target's own scale, p > 0 reweights it toward the channels
// that hold the max (iteratively reweighted least squares on the max), and mu(f) is relative to
// the bin's own gain (lambda tr(H^H W H) / n) or, with global=1, to the mean over the band, so a
// per-frequency ridge does not damp the high frequencies where H is small.

#include "rigdrive/control/iteration.hpp"
#include "rigdrive/signal/fft.hpp"
#include "rigdrive/signal/filter.hpp"
#include "rigdrive/signal/metrics.hpp"
#include "rigdrive/sysid/inverse_fir.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <complex>
#include <optional>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

namespace rigdrive::bench {

struct FrequencyWlsOptions {
  double lambda = 1e-3;   // ridge relative to the bin's (or the band's mean) weighted gain
  double power = 0.0;     // p: weights (m_i / max m)^p on top of 1 / rms(a_i)^2
  bool global = false;    // mu from the band's mean gain instead of the bin's
  double f_low_hz = 0.5, f_high_hz = 50.0;  // bins outside are left at du = 0
  // secant_taps > 0: H corrected before each step by an FIR dH at lags 0..secant_taps-1 fitted
  // to the plays' differences from the best one, dy - H du = dH du, ridge secant_ridge times
  // the regressors' mean energy: the local gain along the iteration's own trajectory, which the
  // noise run sees only on average (flights, stops), with H's time-invariant structure.
  int secant_taps = 0;
  double secant_ridge = 1e-2;
  int secant_plays = 6;  // the last plays kept
  bool verbose = false;  // print the max m_i the model promises after each step
  bool first = false;    // the first drive solved through H too (else Hinv * a)
  // Continuation in band: the k-th proposal fits the error only up to band_steps[k] Hz (then
  // f_high_hz), so that the slow motion, which sets where the tires lift and the stops hit,
  // is right before the high frequencies those events excite are chased.
  std::vector<double> band_steps;
  double pad_s = 2.0;  // zeros either side of the record in the solve, beyond H's length
  // adapt: lambda set per play by the ratio of the actual to the promised decrease (x4 up below
  // 0.25, /4 down above 0.75), within [lambda_min, lambda_max].
  bool adapt = false;
  double lambda_min = 1e-3, lambda_max = 10.0;
};

class FrequencyWls : public control::Strategy {
 public:
  FrequencyWls(const sysid::InverseFir& forward, control::InverseFn first, FrequencyWlsOptions o, std::string label = "fwls")
      : h_(forward), first_(std::move(first)), o_(o), label_(std::move(label)), lambda_(o.lambda) {}
  std::string name() const override { return label_; }
  // first=true: the first drive is the same solve from rest (du for e = a), not Hinv * a.
  signal::TimeHistory first_drive(const signal::TimeHistory& desired) override {
    if (!o_.first) return first_(desired);
    signal::TimeHistory rest = first_(desired);
    rest.data().setZero();
    signal::TimeHistory quiet = desired;
    quiet.data().setZero();
    return propose(desired, rest, quiet);
  }
  void observe(const signal::TimeHistory& drive, const signal::TimeHistory& response) override {
    if (o_.adapt && last_) {
      // Levenberg-Marquardt's trust test: the play's actual decrease of the weighted error
      // against the decrease H promised for the drive as played (the loop may have shortened
      // the step). Close to the promise: trust H further (less ridge); far off: more ridge.
      const Eigen::MatrixXd du = drive.data() - last_->drive;
      const Eigen::MatrixXd promised = last_->error - h_.apply(du);
      const Eigen::MatrixXd actual = last_->desired - response.data();
      auto weighted = [&](const Eigen::MatrixXd& x) { return (x.colwise().squaredNorm().transpose().array() * last_->w.array()).sum(); };
      const double before = weighted(last_->error), predicted = before - weighted(promised), achieved = before - weighted(actual);
      const double rho = predicted > 0 ? achieved / predicted : -1.0;
      const double was = lambda_;
      if (rho > 0.75) lambda_ = std::max(o_.lambda_min, lambda_ / 4);
      if (rho < 0.25) lambda_ = std::min(o_.lambda_max, lambda_ * 4);
      if (o_.verbose) std::printf("      fwls: actual / promised decrease %.2f, lambda %.3g -> %.3g\n", rho, was, lambda_);
      last_.reset();
    }
    if (o_.secant_taps <= 0) return;
    plays_.emplace_back(drive.data(), response.data());
    if (static_cast<int>(plays_.size()) > o_.secant_plays + 1) plays_.erase(plays_.begin());
  }

  signal::TimeHistory propose(const signal::TimeHistory& desired, const signal::TimeHistory& best_drive,
                              const signal::TimeHistory& best_response) override {
    const Eigen::MatrixXd e = desired.data() - best_response.data();
    const Eigen::Index n = e.rows(), m = e.cols(), d = best_drive.channels();
    const Eigen::VectorXd ratio = signal::rms_error_ratio(desired.data(), best_response.data());
    Eigen::VectorXd w(m);
    for (Eigen::Index i = 0; i < m; ++i) {
      const double rms = std::sqrt(desired.data().col(i).squaredNorm() / static_cast<double>(n));
      w[i] = std::pow(ratio[i] / ratio.maxCoeff(), o_.power) / (rms * rms);
    }
    const Eigen::MatrixXd dh = secant_correction(best_drive.data(), best_response.data());
    const double fs = desired.sample_rate();
    // The error sits `pad` samples into the buffer: the step's anticipating (acausal) part then
    // lands in the padding before it instead of wrapping round to the record's end, and what
    // falls outside the record is dropped (a drive cannot act before the record starts).
    const Eigen::Index pad = static_cast<Eigen::Index>(std::lround(o_.pad_s * fs)) + h_.kmax() + 1;
    const Eigen::Index nfft = signal::fast_fft_size(n + 2 * pad);
    const Eigen::Index bins = nfft / 2 + 1;
    auto spectrum = [&](const Eigen::VectorXd& x) {
      Eigen::VectorXd buffer = Eigen::VectorXd::Zero(nfft);
      buffer.segment(pad, n) = x;
      return Eigen::VectorXcd(signal::rfft(buffer, nfft));
    };
    std::vector<Eigen::VectorXcd> ef(static_cast<std::size_t>(m));
    for (Eigen::Index i = 0; i < m; ++i) ef[static_cast<std::size_t>(i)] = spectrum(e.col(i));
    // H(f), responses x drives per bin, from the taps at lags 0..K.
    std::vector<Eigen::MatrixXcd> hf(static_cast<std::size_t>(bins), Eigen::MatrixXcd::Zero(m, d));
    for (Eigen::Index i = 0; i < m; ++i) {
      for (Eigen::Index j = 0; j < d; ++j) {
        Eigen::VectorXd taps = Eigen::VectorXd::Zero(nfft);
        for (int k = h_.kmin(); k <= h_.kmax(); ++k) taps[(k + nfft) % nfft] = h_.tap(k)(i, j);
        for (Eigen::Index k = 0; dh.size() > 0 && k < o_.secant_taps; ++k) taps[k] += dh(j * o_.secant_taps + k, i);
        const Eigen::VectorXcd sp = signal::rfft(taps, nfft);
        for (Eigen::Index b = 0; b < bins; ++b) hf[static_cast<std::size_t>(b)](i, j) = sp[b];
      }
    }
    const std::size_t k = proposals_++;
    const double top = k < o_.band_steps.size() ? o_.band_steps[k] : o_.f_high_hz;
    // A raised-cosine taper over the band's edges (0.5 Hz wide at the bottom, 2 Hz at the top)
    // rather than a brick wall, whose slowly decaying ringing would run out of the record.
    auto taper = [&](Eigen::Index b) {
      const double f = fs * static_cast<double>(b) / static_cast<double>(nfft);
      auto edge = [](double x) { return x <= 0 ? 0.0 : x >= 1 ? 1.0 : 0.5 - 0.5 * std::cos(3.141592653589793 * x); };
      return edge((f - (o_.f_low_hz - 0.25)) / 0.5) * edge(((top + 1.0) - f) / 2.0);
    };
    double mean_gain = 0;
    long counted = 0;
    for (Eigen::Index b = 0; b < bins; ++b) {
      if (taper(b) <= 0) continue;
      const Eigen::MatrixXcd& H = hf[static_cast<std::size_t>(b)];
      mean_gain += (H.adjoint() * w.asDiagonal() * H).trace().real() / static_cast<double>(d);
      ++counted;
    }
    mean_gain /= static_cast<double>(std::max<long>(1, counted));
    std::vector<Eigen::VectorXcd> uf(static_cast<std::size_t>(d), Eigen::VectorXcd::Zero(bins));
    for (Eigen::Index b = 0; b < bins; ++b) {
      const double t = taper(b);
      if (t <= 0) continue;
      const Eigen::MatrixXcd& H = hf[static_cast<std::size_t>(b)];
      Eigen::VectorXcd eb(m);
      for (Eigen::Index i = 0; i < m; ++i) eb[i] = ef[static_cast<std::size_t>(i)][b];
      Eigen::MatrixXcd A = H.adjoint() * w.asDiagonal() * H;
      const double mu = lambda_ * (o_.global ? mean_gain : A.trace().real() / static_cast<double>(d));
      A.diagonal().array() += mu;
      const Eigen::VectorXcd x = t * A.ldlt().solve(H.adjoint() * (w.asDiagonal() * eb));
      for (Eigen::Index j = 0; j < d; ++j) uf[static_cast<std::size_t>(j)][b] = x[j];
    }
    if (o_.adapt) last_ = Step{desired.data(), best_drive.data(), e, w};
    signal::TimeHistory next = best_drive;
    double kept = 0, all = 0;
    for (Eigen::Index j = 0; j < d; ++j) {
      const Eigen::VectorXd full = signal::irfft(uf[static_cast<std::size_t>(j)], nfft);
      next.data().col(j) += full.segment(pad, n);
      kept += full.segment(pad, n).squaredNorm();
      all += full.squaredNorm();
    }
    if (o_.verbose) {
      // What the model promises: max m_i left if the plant were H (time-domain FIR, the step
      // as it plays): what the step cannot reach in the model (above the band, outside H's
      // range, the ridge, what fell outside the record).
      const Eigen::MatrixXd du = next.data() - best_drive.data();
      const Eigen::MatrixXd h_time = h_.apply(du);
      const Eigen::MatrixXd left = e - h_time;
      const Eigen::VectorXd promised = signal::rms_error_ratio(desired.data(), desired.data() - left);
      // The bins' bookkeeping against the FIR: H du of the kept step by the bins (exact for a
      // causal FIR with this padding; not checked with a secant dH, which h_ lacks).
      double mismatch = -1;
      if (dh.size() == 0) {
        double num = 0;
        std::vector<Eigen::VectorXcd> dfu(static_cast<std::size_t>(d));
        for (Eigen::Index j = 0; j < d; ++j) dfu[static_cast<std::size_t>(j)] = spectrum(du.col(j));
        for (Eigen::Index i = 0; i < m; ++i) {
          Eigen::VectorXcd y = Eigen::VectorXcd::Zero(bins);
          for (Eigen::Index b = 0; b < bins; ++b) {
            for (Eigen::Index j = 0; j < d; ++j) y[b] += hf[static_cast<std::size_t>(b)](i, j) * dfu[static_cast<std::size_t>(j)][b];
          }
          num += (signal::irfft(y, nfft).segment(pad, n) - h_time.col(i)).squaredNorm();
        }
        mismatch = std::sqrt(num) / std::max(1e-300, h_time.norm());
      }
      // Of the error now, what lies above the band's top edge, where no drive change acts directly.
      const Eigen::MatrixXd above = signal::band_pass(e, fs, {o_.f_high_hz, 0.0, 1.0});
      const Eigen::VectorXd above_m = signal::rms_error_ratio(desired.data(), desired.data() - above);
      std::printf("      fwls: max m_i now %.4f (of the error above %g Hz alone %.4f), in the model after the step %.4f (per channel",
                  ratio.maxCoeff(), o_.f_high_hz, above_m.maxCoeff(), promised.maxCoeff());
      for (Eigen::Index i = 0; i < m; ++i) std::printf(" %.4f", promised[i]);
      std::printf("); step energy outside the record %.1f %%; |H du by bins - by the FIR| / |H du| = %.1e\n",
                  100 * (1 - kept / std::max(1e-300, all)), mismatch);
    }
    return next;
  }

 private:
  // dH (drives x lags rows, responses columns) from the kept plays' differences from the best.
  Eigen::MatrixXd secant_correction(const Eigen::MatrixXd& u0, const Eigen::MatrixXd& y0) const {
    const int T = o_.secant_taps;
    if (T <= 0) return {};
    const Eigen::Index n = u0.rows(), d = u0.cols(), m = y0.cols(), p = d * T;
    Eigen::MatrixXd G = Eigen::MatrixXd::Zero(p, p), B = Eigen::MatrixXd::Zero(p, m);
    int pairs = 0;
    for (const auto& [u, y] : plays_) {
      const Eigen::MatrixXd du = u - u0;
      if (du.squaredNorm() <= 1e-18 * u0.squaredNorm()) continue;  // the best play itself
      Eigen::MatrixXd dy = y - y0;
      Eigen::MatrixXd X = Eigen::MatrixXd::Zero(n, p);
      for (Eigen::Index j = 0; j < d; ++j) {
        for (int k = 0; k < T; ++k) X.col(j * T + k).tail(n - k) = du.col(j).head(n - k);
      }
      dy -= h_.apply(du);  // the forward FIR's taps are responses x drives: apply() is H du
      G.noalias() += X.transpose() * X;
      B.noalias() += X.transpose() * dy;
      ++pairs;
    }
    if (pairs == 0) return {};
    const double ridge = o_.secant_ridge * G.trace() / static_cast<double>(p);
    G.diagonal().array() += ridge;
    return G.ldlt().solve(B);
  }

  sysid::InverseFir h_;
  control::InverseFn first_;
  FrequencyWlsOptions o_;
  std::string label_;
  std::vector<std::pair<Eigen::MatrixXd, Eigen::MatrixXd>> plays_;  // drive, response
  std::size_t proposals_ = 0;
  double lambda_ = 0;  // the ridge now (o_.lambda at first; adapted with o_.adapt)
  struct Step {
    Eigen::MatrixXd desired, drive, error;
    Eigen::VectorXd w;
  };
  std::optional<Step> last_;  // the last proposal, for the trust test on its play
};

}  // namespace rigdrive::bench
