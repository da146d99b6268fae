#include "rigdrive/control/worst_stretch.hpp"

#include "rigdrive/signal/metrics.hpp"

#include <algorithm>
#include <stdexcept>

namespace rigdrive::control {

ErrorStretch worst_stretch(const signal::TimeHistory& desired, const signal::TimeHistory& response, double smooth_s, double share) {
  return worst_stretches(desired, response, smooth_s, share, 1, 0.0).front();
}

std::vector<ErrorStretch> worst_stretches(const signal::TimeHistory& desired, const signal::TimeHistory& response, double smooth_s,
                                          double share, int count, double gap_s) {
  if (desired.samples() != response.samples() || desired.channels() != response.channels() || desired.samples() == 0) {
    throw std::invalid_argument("worst stretch: the desired and the achieved response must be the same non-empty shape");
  }
  if (!(smooth_s > 0) || !(share > 0 && share < 1)) {
    throw std::invalid_argument("worst stretch: need smooth_s > 0 and 0 < share < 1");
  }
  if (count < 1 || !(gap_s >= 0)) throw std::invalid_argument("worst stretches: need count >= 1 and gap_s >= 0");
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
  const double total = energy.sum();
  const auto gap = static_cast<Eigen::Index>(gap_s * fs);
  std::vector<bool> taken(static_cast<std::size_t>(n), false);
  auto free_at = [&](Eigen::Index t) { return !taken[static_cast<std::size_t>(t)]; };
  std::vector<ErrorStretch> out;
  for (int i = 0; i < count; ++i) {
    Eigen::Index peak = -1;
    for (Eigen::Index t = 0; t < n; ++t) {
      if (free_at(t) && (peak < 0 || smooth[t] > smooth[peak])) peak = t;
    }
    if (peak < 0 || (i > 0 && !(smooth[peak] > 0))) break;
    Eigen::Index from = peak, to = peak;
    while (from > 0 && free_at(from - 1) && smooth[from - 1] >= share * smooth[peak]) --from;
    while (to + 1 < n && free_at(to + 1) && smooth[to + 1] >= share * smooth[peak]) ++to;
    for (Eigen::Index t = std::max<Eigen::Index>(0, from - gap); t < std::min(n, to + 1 + gap); ++t) taken[static_cast<std::size_t>(t)] = true;
    out.push_back({from, to + 1, total > 0 ? energy.segment(from, to + 1 - from).sum() / total : 0.0});
  }
  std::sort(out.begin(), out.end(), [](const ErrorStretch& x, const ErrorStretch& y) { return x.first < y.first; });
  return out;
}

}  // namespace rigdrive::control
