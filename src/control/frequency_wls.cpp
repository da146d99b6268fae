#include "rigdrive/control/frequency_wls.hpp"

#include "rigdrive/signal/fft.hpp"
#include "rigdrive/signal/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <numbers>
#include <stdexcept>
#include <utility>

namespace rigdrive::control {

namespace {

// Each response channel's weight in the step's least squares: (m_i / max m)^p / rms(a_i)^2, the
// error in the target's own scale, leaning toward the channels that hold the max.
Eigen::VectorXd error_weights(const Eigen::MatrixXd& desired, const Eigen::VectorXd& ratio, double power) {
  const Eigen::VectorXd rms = signal::rms(desired);
  const double worst = std::max(ratio.maxCoeff(), 1e-300);
  Eigen::VectorXd w(rms.size());
  for (Eigen::Index i = 0; i < w.size(); ++i) w[i] = rms[i] > 0 ? std::pow(ratio[i] / worst, power) / (rms[i] * rms[i]) : 0.0;
  return w;
}

}  // namespace

ForwardSpectrum::ForwardSpectrum(const sysid::InverseFir& forward, Eigen::Index nfft) : nfft_(nfft) {
  if (forward.kmin() < 0) throw std::invalid_argument("ForwardSpectrum: H must be causal (lags from 0)");
  const Eigen::Index m = forward.tap(forward.kmin()).rows(), d = forward.tap(forward.kmin()).cols();
  const Eigen::Index bins = nfft / 2 + 1;
  h_.assign(static_cast<std::size_t>(bins), Eigen::MatrixXcd::Zero(m, d));
  for (Eigen::Index i = 0; i < m; ++i) {
    for (Eigen::Index j = 0; j < d; ++j) {
      Eigen::VectorXd taps = Eigen::VectorXd::Zero(nfft);
      for (int k = forward.kmin(); k <= forward.kmax(); ++k) taps[k % nfft] = forward.tap(k)(i, j);
      const Eigen::VectorXcd sp = signal::rfft(taps, nfft);
      for (Eigen::Index b = 0; b < bins; ++b) h_[static_cast<std::size_t>(b)](i, j) = sp[b];
    }
  }
}

std::vector<Eigen::VectorXcd> ForwardSpectrum::spectra(const Eigen::MatrixXd& x, Eigen::Index pad) const {
  std::vector<Eigen::VectorXcd> out;
  out.reserve(static_cast<std::size_t>(x.cols()));
  for (Eigen::Index c = 0; c < x.cols(); ++c) {
    Eigen::VectorXd buffer = Eigen::VectorXd::Zero(nfft_);
    buffer.segment(pad, x.rows()) = x.col(c);
    out.emplace_back(signal::rfft(buffer, nfft_));
  }
  return out;
}

Eigen::MatrixXd ForwardSpectrum::apply(const Eigen::MatrixXd& du, Eigen::Index pad) const {
  const std::vector<Eigen::VectorXcd> uf = spectra(du, pad);
  const Eigen::Index m = h_.front().rows(), d = h_.front().cols();
  Eigen::MatrixXd y(du.rows(), m);
  for (Eigen::Index i = 0; i < m; ++i) {
    Eigen::VectorXcd yf = Eigen::VectorXcd::Zero(bins());
    for (Eigen::Index b = 0; b < bins(); ++b) {
      for (Eigen::Index j = 0; j < d; ++j) yf[b] += at(b)(i, j) * uf[static_cast<std::size_t>(j)][b];
    }
    y.col(i) = signal::irfft(yf, nfft_).segment(pad, du.rows());
  }
  return y;
}

FrequencyWls::FrequencyWls(const sysid::InverseFir& forward, InverseFn first, FrequencyWlsOptions options, Log log,
                           std::string label)
    : h_(forward), first_(std::move(first)), o_(std::move(options)), log_(std::move(log)), label_(std::move(label)),
      lambda_(o_.lambda) {
  if (h_.kmin() < 0) throw std::invalid_argument("frequency-wls: the forward FIR H must be causal (lags from 0)");
  if (!(o_.lambda > 0) || !(o_.lambda_min > 0) || !(o_.lambda_max >= o_.lambda_min)) {
    throw std::invalid_argument("frequency-wls: lambda, lambda_min must be > 0 and lambda_max >= lambda_min");
  }
  if (!(o_.f_high_hz > o_.f_low_hz) || o_.pad_s < 0) throw std::invalid_argument("frequency-wls: needs f_low_hz < f_high_hz, pad_s >= 0");
}

signal::TimeHistory FrequencyWls::first_drive(const signal::TimeHistory& desired) {
  signal::TimeHistory c0 = first_(desired);
  if (o_.adapt && o_.trust_first) {
    // From rest every m_i is 1: the weights are the targets' scales alone.
    const Eigen::VectorXd w = error_weights(desired.data(), Eigen::VectorXd::Ones(desired.channels()), o_.power);
    last_ = Step{desired.data(), Eigen::MatrixXd::Zero(c0.samples(), c0.channels()), desired.data(), w};
  }
  return c0;
}

void FrequencyWls::observe(const signal::TimeHistory& drive, const signal::TimeHistory& response) {
  if (!o_.adapt || !last_) return;
  if (drive.data().rows() != last_->drive.rows() || drive.data().cols() != last_->drive.cols() ||
      response.data().rows() != last_->desired.rows() || response.data().cols() != last_->desired.cols()) {
    last_.reset();  // not the play of the last proposal (a wrapper's shorter play): no test
    return;
  }
  // The play's actual decrease of the weighted error against the decrease H promised for the
  // drive as played (the loop may have shortened the step). Close to the promise: trust H
  // further (less ridge); far off: more ridge.
  const Eigen::MatrixXd du = drive.data() - last_->drive;
  const Eigen::MatrixXd promised = last_->error - h_.apply(du);
  const Eigen::MatrixXd actual = last_->desired - response.data();
  auto weighted = [&](const Eigen::MatrixXd& x) { return (x.colwise().squaredNorm().transpose().array() * last_->w.array()).sum(); };
  const double before = weighted(last_->error), predicted = before - weighted(promised), achieved = before - weighted(actual);
  const double rho = predicted > 0 ? achieved / predicted : -1.0;
  const double was = lambda_;
  if (rho > 0.75) lambda_ = std::max(o_.lambda_min, lambda_ / 4);
  if (rho < 0.25) lambda_ = std::min(o_.lambda_max, lambda_ * 4);
  ratio_ = rho;
  last_.reset();
  if (log_) {
    char line[160];
    std::snprintf(line, sizeof line, "actual / promised decrease %.2f, lambda %.3g -> %.3g", rho, was, lambda_);
    log_(line);
  }
}

signal::TimeHistory FrequencyWls::propose(const signal::TimeHistory& desired, const signal::TimeHistory& best_drive,
                                          const signal::TimeHistory& best_response) {
  const Eigen::MatrixXd e = desired.data() - best_response.data();
  const Eigen::Index n = e.rows(), m = e.cols(), d = best_drive.channels();
  const Eigen::VectorXd w = error_weights(desired.data(), signal::rms_error_ratio(desired.data(), best_response.data()), o_.power);
  const double fs = desired.sample_rate();
  // The error sits `pad` samples into the buffer: the step's anticipating (acausal) part lands in
  // the padding before it instead of wrapping round to the record's end, and what falls outside
  // the record is dropped (a drive cannot act before the record starts).
  const Eigen::Index pad = static_cast<Eigen::Index>(std::lround(o_.pad_s * fs)) + h_.kmax() + 1;
  const Eigen::Index nfft = signal::fast_fft_size(n + 2 * pad);
  const ForwardSpectrum hf(h_, nfft);
  const std::vector<Eigen::VectorXcd> ef = hf.spectra(e, pad);
  const std::size_t k = proposals_++;
  const double top = k < o_.band_steps.size() ? o_.band_steps[k] : o_.f_high_hz;
  // A raised-cosine taper over the band's edges (0.5 Hz wide at the bottom, 2 Hz at the top)
  // rather than a brick wall, whose slowly decaying ringing would run out of the record.
  auto taper = [&](Eigen::Index b) {
    const double f = fs * static_cast<double>(b) / static_cast<double>(nfft);
    auto edge = [](double x) { return x <= 0 ? 0.0 : x >= 1 ? 1.0 : 0.5 - 0.5 * std::cos(std::numbers::pi * x); };
    return edge((f - (o_.f_low_hz - 0.25)) / 0.5) * edge(((top + 1.0) - f) / 2.0);
  };
  std::vector<Eigen::VectorXcd> uf(static_cast<std::size_t>(d), Eigen::VectorXcd::Zero(hf.bins()));
  for (Eigen::Index b = 0; b < hf.bins(); ++b) {
    const double t = taper(b);
    if (t <= 0) continue;
    const Eigen::MatrixXcd& H = hf.at(b);
    Eigen::VectorXcd eb(m);
    for (Eigen::Index i = 0; i < m; ++i) eb[i] = ef[static_cast<std::size_t>(i)][b];
    Eigen::MatrixXcd A = H.adjoint() * w.asDiagonal() * H;
    const double mu = lambda_ * A.trace().real() / static_cast<double>(d);
    if (!(mu > 0)) continue;  // no gain at this bin: nothing to solve for
    A.diagonal().array() += mu;
    const Eigen::VectorXcd x = t * A.ldlt().solve(H.adjoint() * (w.asDiagonal() * eb));
    for (Eigen::Index j = 0; j < d; ++j) uf[static_cast<std::size_t>(j)][b] = x[j];
  }
  if (o_.adapt) last_ = Step{desired.data(), best_drive.data(), e, w};
  signal::TimeHistory next = best_drive;
  for (Eigen::Index j = 0; j < d; ++j) next.data().col(j) += signal::irfft(uf[static_cast<std::size_t>(j)], nfft).segment(pad, n);
  return next;
}

}  // namespace rigdrive::control
