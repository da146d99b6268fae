#include "rigdrive/signal/filter.hpp"

#include "rigdrive/signal/fft.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace rigdrive::signal {

double band_pass_gain(const BandPass& b, double f) {
  const double half = b.transition_hz / 2.0;
  double g = 1.0;
  auto edge = [&](double x) {  // 0 at x <= -half, 1 at x >= +half
    if (half <= 0.0) return x >= 0.0 ? 1.0 : 0.0;
    if (x <= -half) return 0.0;
    if (x >= half) return 1.0;
    return 0.5 - 0.5 * std::cos(std::numbers::pi * (x + half) / (2.0 * half));
  };
  if (b.f_low_hz > 0.0) g *= edge(f - b.f_low_hz);
  if (b.f_high_hz > 0.0) g *= edge(b.f_high_hz - f);
  return g;
}

Eigen::MatrixXd band_pass(const Eigen::Ref<const Eigen::MatrixXd>& x, double fs, const BandPass& band) {
  if (!(fs > 0.0)) throw std::invalid_argument("band pass: sample rate must be positive");
  if (band.f_high_hz > 0.0 && band.f_low_hz >= band.f_high_hz) {
    throw std::invalid_argument("band pass: f_low must be below f_high");
  }
  const Eigen::Index n = x.rows();
  Eigen::MatrixXd out(n, x.cols());
  if (n == 0) return out;
  if (n < 2) throw std::invalid_argument("band pass: a record of 1 sample has no spectrum to filter; at least 2 needed");
  // Mirror-extend by up to a quarter record each side so the circular FFT sees no step at the ends.
  const Eigen::Index pad = std::min<Eigen::Index>(n - 1, std::max<Eigen::Index>(n / 4, 1));
  const Eigen::Index total = n + 2 * pad;
  const Eigen::Index nfft = fast_fft_size(total);
  Eigen::VectorXd gain(nfft / 2 + 1);
  for (Eigen::Index k = 0; k < gain.size(); ++k) gain[k] = band_pass_gain(band, static_cast<double>(k) * fs / static_cast<double>(nfft));
  for (Eigen::Index c = 0; c < x.cols(); ++c) {
    Eigen::VectorXd ext = Eigen::VectorXd::Zero(nfft);
    for (Eigen::Index i = 0; i < pad; ++i) ext[i] = x(pad - i, c);
    ext.segment(pad, n) = x.col(c);
    for (Eigen::Index i = 0; i < pad; ++i) ext[pad + n + i] = x(n - 2 - std::min(i, n - 2), c);
    Eigen::VectorXcd spec = rfft(ext, nfft);
    spec = spec.cwiseProduct(gain.cast<std::complex<double>>());
    out.col(c) = irfft(spec, nfft).segment(pad, n);
  }
  return out;
}

TimeHistory resample(const TimeHistory& th, double new_rate) {
  if (!(new_rate > 0.0) || !std::isfinite(new_rate)) throw std::invalid_argument("resample: new rate must be positive");
  const Eigen::Index n = th.samples();
  const auto m = static_cast<Eigen::Index>(std::llround(static_cast<double>(n) * new_rate / th.sample_rate()));
  if (n < 2 || m < 2) throw std::invalid_argument("resample: the record is too short");
  if (m > 400'000'000) throw std::invalid_argument("resample: the result would exceed 4e8 samples per channel");
  Eigen::MatrixXd out(m, th.channels());
  const Eigen::Index common = std::min(n, m) / 2 + 1;  // spectral lines kept
  for (Eigen::Index c = 0; c < th.channels(); ++c) {
    const Eigen::VectorXcd x = rfft(th.channel(c), n);
    Eigen::VectorXcd y = Eigen::VectorXcd::Zero(m / 2 + 1);
    y.head(common) = x.head(common);
    // A line at the Nyquist of the shorter record is split between +f and -f (scipy's rule).
    const Eigen::Index shorter = std::min(n, m);
    if (shorter % 2 == 0) {
      const Eigen::Index k = shorter / 2;
      if (m > n) y[k] = x[k] * 0.5;               // upsampling: half stays at +f, half goes to -f
      else if (m < n) y[k] = 2.0 * x[k].real();   // downsampling: +f and -f fold onto one real line
    }
    out.col(c) = irfft(y, m) * (static_cast<double>(m) / static_cast<double>(n));
  }
  return TimeHistory(th.channel_infos(), new_rate, std::move(out));
}

}  // namespace rigdrive::signal
