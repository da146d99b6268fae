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
  // Lags that leave less than half the shorter record overlapping are not searched: on a few
  // samples any two records correlate.
  const Eigen::Index half = std::max<Eigen::Index>(1, std::min(ld, la) / 2);
  const Eigen::Index lo = std::max(-max_lag, half - ld), hi = std::min(max_lag, la - half);
  // Linear (not circular) correlation: pad to cover both records' full lengths.
  const Eigen::Index nfft = fast_fft_size(ld + la);
  Eigen::VectorXd score = Eigen::VectorXd::Zero(hi - lo + 1);
  for (Eigen::Index c = 0; c < desired.cols(); ++c) {
    const Eigen::VectorXd d = desired.col(c).array() - desired.col(c).mean();
    const Eigen::VectorXd a = achieved.col(c).array() - achieved.col(c).mean();
    if (!(d.squaredNorm() > 0.0 && a.squaredNorm() > 0.0)) continue;  // a flat channel says nothing about the lag
    const Eigen::VectorXcd spectrum = rfft(d, nfft).conjugate().cwiseProduct(rfft(a, nfft));
    const Eigen::VectorXd r = irfft(spectrum, nfft);  // r[l mod nfft] = sum_k d[k] a[k + l]
    // Each lag normalized by the energy of the parts that overlap at it, so a lag is not
    // preferred for overlapping more (cumulative sums of squares give each part's energy).
    Eigen::VectorXd ed(ld + 1), ea(la + 1);
    ed[0] = ea[0] = 0.0;
    for (Eigen::Index k = 0; k < ld; ++k) ed[k + 1] = ed[k] + d[k] * d[k];
    for (Eigen::Index k = 0; k < la; ++k) ea[k + 1] = ea[k] + a[k] * a[k];
    for (Eigen::Index l = lo; l <= hi; ++l) {
      const Eigen::Index d0 = std::max<Eigen::Index>(0, -l), a0 = std::max<Eigen::Index>(0, l);
      const Eigen::Index n = std::min(ld - d0, la - a0);
      const double norm = std::sqrt((ed[d0 + n] - ed[d0]) * (ea[a0 + n] - ea[a0]));
      if (norm > 0.0) score[l - lo] += r[(l + nfft) % nfft] / norm;
    }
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
