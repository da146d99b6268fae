#include "rigdrive/control/worst_stretch.hpp"

#include "rigdrive/signal/metrics.hpp"

#include <algorithm>
#include <stdexcept>

namespace rigdrive::control {

ErrorStretch worst_stretch(const signal::TimeHistory& desired, const signal::TimeHistory& response, double smooth_s, double share) {
  if (desired.samples() != response.samples() || desired.channels() != response.channels() || desired.samples() == 0) {
    throw std::invalid_argument("worst stretch: the desired and the achieved response must be the same non-empty shape");
  }
  if (!(smooth_s > 0) || !(share > 0 && share < 1)) {
    throw std::invalid_argument("worst stretch: need smooth_s > 0 and 0 < share < 1");
  }
  const double fs = desired.sample_rate();
  const Eigen::MatrixXd e = (desired.data() - response.data()) * signal::rms(desired).cwiseInverse().asDiagonal();
  const Eigen::VectorXd energy = e.rowwise().squaredNorm();
  const Eigen::Index n = energy.size();
  const auto half = std::max<Eigen::Index>(1, static_cast<Eigen::Index>(0.5 * smooth_s * fs));
  Eigen::VectorXd smooth(n);
  for (Eigen::Index t = 0; t < n; ++t) {
    const Eigen::Index a = std::max<Eigen::Index>(0, t - half), b = std::min(n, t + half + 1);
    smooth[t] = energy.segment(a, b - a).mean();
  }
  Eigen::Index peak = 0;
  smooth.maxCoeff(&peak);
  Eigen::Index from = peak, to = peak;
  while (from > 0 && smooth[from - 1] >= share * smooth[peak]) --from;
  while (to + 1 < n && smooth[to + 1] >= share * smooth[peak]) ++to;
  const double total = energy.sum();
  return {from, to + 1, total > 0 ? energy.segment(from, to + 1 - from).sum() / total : 0.0};
}

}  // namespace rigdrive::control
