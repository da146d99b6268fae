#include "rigdrive/sysid/inverse_fir.hpp"

#include "rigdrive/signal/fft.hpp"
#include "rigdrive/signal/sample_rate.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace rigdrive::sysid {

InverseFir::InverseFir(int kmin, std::vector<Eigen::MatrixXd> taps, double sample_rate_hz)
    : kmin_(kmin), taps_(std::move(taps)), sample_rate_hz_(sample_rate_hz) {
  if (taps_.empty()) throw std::invalid_argument("inverse FIR: no taps");
  if (!(sample_rate_hz_ > 0.0) || !std::isfinite(sample_rate_hz_)) {
    throw std::invalid_argument("inverse FIR: sample rate must be positive, got " + std::to_string(sample_rate_hz));
  }
  const Eigen::Index n = taps_.front().rows(), m = taps_.front().cols();
  if (n == 0 || m == 0) throw std::invalid_argument("inverse FIR: taps must have at least one drive and response");
  for (std::size_t i = 0; i < taps_.size(); ++i) {
    if (taps_[i].rows() != n || taps_[i].cols() != m) {
      throw std::invalid_argument("inverse FIR: tap at lag " + std::to_string(kmin + static_cast<int>(i)) +
                                  " is " + std::to_string(taps_[i].rows()) + "x" + std::to_string(taps_[i].cols()) +
                                  ", expected " + std::to_string(n) + "x" + std::to_string(m));
    }
  }
  drive_scale_ = Eigen::VectorXd::Ones(n);
  response_scale_ = Eigen::VectorXd::Ones(m);
}

const Eigen::MatrixXd& InverseFir::tap(int lag) const {
  if (lag < kmin() || lag > kmax()) {
    throw std::out_of_range("inverse FIR: lag " + std::to_string(lag) + " outside " + std::to_string(kmin()) +
                            ".." + std::to_string(kmax()));
  }
  return taps_[static_cast<std::size_t>(lag - kmin_)];
}

Eigen::VectorXd InverseFir::impulse_response(Eigen::Index drive, Eigen::Index response) const {
  if (drive < 0 || drive >= drives() || response < 0 || response >= responses()) {
    throw std::out_of_range("inverse FIR: no path from response " + std::to_string(response) + " to drive " +
                            std::to_string(drive));
  }
  Eigen::VectorXd h(taps());
  for (int p = 0; p < taps(); ++p) h[p] = taps_[static_cast<std::size_t>(p)](drive, response);
  return h;
}

Eigen::MatrixXd InverseFir::apply(const Eigen::Ref<const Eigen::MatrixXd>& a) const {
  if (taps_.empty()) throw std::logic_error("inverse FIR: empty model applied");
  if (a.cols() != responses()) {
    throw std::invalid_argument("inverse FIR: response has " + std::to_string(a.cols()) +
                                " channels, the model expects " + std::to_string(responses()));
  }
  const Eigen::Index len = a.rows(), r = taps(), n = drives(), m = responses();
  Eigen::MatrixXd c = Eigen::MatrixXd::Zero(len, n);
  if (len == 0) return c;
  // With g(p) = Hinv(kmin + p), c(k) = (g * a)(k - kmin): one linear convolution of length
  // len + r - 1 per channel pair, done circularly in an FFT long enough not to wrap.
  const Eigen::Index nfft = signal::fast_fft_size(len + r - 1);
  std::vector<Eigen::VectorXcd> a_spec;
  a_spec.reserve(static_cast<std::size_t>(m));
  for (Eigen::Index j = 0; j < m; ++j) a_spec.push_back(signal::rfft(a.col(j), nfft));
  for (Eigen::Index d = 0; d < n; ++d) {
    Eigen::VectorXcd acc = Eigen::VectorXcd::Zero(nfft / 2 + 1);
    for (Eigen::Index j = 0; j < m; ++j) {
      acc += (signal::rfft(impulse_response(d, j), nfft).array() * a_spec[static_cast<std::size_t>(j)].array()).matrix();
    }
    const Eigen::VectorXd y = signal::irfft(acc, nfft);
    for (Eigen::Index k = 0; k < len; ++k) {
      const Eigen::Index idx = k - kmin_;
      if (idx >= 0 && idx < len + r - 1) c(k, d) = y[idx];
    }
  }
  return c;
}

signal::TimeHistory InverseFir::apply(const signal::TimeHistory& response) const {
  if (!signal::same_rate(response, sample_rate_hz_)) {
    throw std::invalid_argument("inverse FIR: the response runs at " +
                                signal::describe_rates(response, sample_rate_hz_, "the model's rate"));
  }
  std::vector<signal::ChannelInfo> names = drive_channels_;
  if (static_cast<Eigen::Index>(names.size()) != drives()) names = signal::numbered_channels(drives());
  return signal::TimeHistory(std::move(names), sample_rate_hz_, apply(response.data()));
}

}  // namespace rigdrive::sysid
