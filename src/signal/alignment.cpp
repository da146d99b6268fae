#include "rigdrive/signal/alignment.hpp"

#include "rigdrive/signal/fft.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace rigdrive::signal {

Alignment align(const Eigen::Ref<const Eigen::MatrixXd>& desired, const Eigen::Ref<const Eigen::MatrixXd>& achieved,
                Eigen::Index max_lag) {
  if (desired.cols() != achieved.cols()) {
    throw std::invalid_argument("align: " + std::to_string(desired.cols()) + " desired channels but " +
                                std::to_string(achieved.cols()) + " achieved");
  }
  if (desired.rows() == 0 || achieved.rows() == 0 || desired.cols() == 0) throw std::invalid_argument("align: empty record");
  if (max_lag < 0) throw std::invalid_argument("align: negative lag window");
  const Eigen::Index ld = desired.rows(), la = achieved.rows();
  const Eigen::Index lo = std::max(-max_lag, -(ld - 1)), hi = std::min(max_lag, la - 1);
  // Linear (not circular) correlation: pad to cover both records' full lengths.
  const Eigen::Index nfft = fast_fft_size(ld + la);
  Eigen::VectorXd score = Eigen::VectorXd::Zero(hi - lo + 1);
  for (Eigen::Index c = 0; c < desired.cols(); ++c) {
    const Eigen::VectorXd d = desired.col(c).array() - desired.col(c).mean();
    const Eigen::VectorXd a = achieved.col(c).array() - achieved.col(c).mean();
    const double norm = d.norm() * a.norm();
    if (!(norm > 0.0)) continue;  // a flat channel says nothing about the lag
    const Eigen::VectorXcd spectrum = rfft(d, nfft).conjugate().cwiseProduct(rfft(a, nfft));
    const Eigen::VectorXd r = irfft(spectrum, nfft);  // r[l mod nfft] = sum_k d[k] a[k + l]
    for (Eigen::Index l = lo; l <= hi; ++l) score[l - lo] += r[(l + nfft) % nfft] / norm;
  }
  Alignment out;
  double best = -std::numeric_limits<double>::infinity();
  for (Eigen::Index l = lo; l <= hi; ++l) {
    const double s = score[l - lo];
    if (s > best || (s == best && std::abs(l) < std::abs(out.lag))) {
      best = s;
      out.lag = l;
    }
  }
  out.correlation = best / static_cast<double>(desired.cols());
  out.desired_first = std::max<Eigen::Index>(0, -out.lag);
  out.achieved_first = std::max<Eigen::Index>(0, out.lag);
  out.samples = std::min(ld - out.desired_first, la - out.achieved_first);
  return out;
}

}  // namespace rigdrive::signal
