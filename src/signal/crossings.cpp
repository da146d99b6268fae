#include "rigdrive/signal/crossings.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace rigdrive::signal {

Eigen::VectorXd crossing_levels(double lo, double hi, Eigen::Index count) {
  if (count < 1) throw std::invalid_argument("crossing levels: count must be at least 1");
  if (!(hi >= lo)) throw std::invalid_argument("crossing levels: upper level below the lower one");
  if (count == 1) return Eigen::VectorXd::Constant(1, lo);
  return Eigen::VectorXd::LinSpaced(count, lo, hi);
}

Eigen::VectorXd level_crossings(const std::vector<double>& tp, const Eigen::Ref<const Eigen::VectorXd>& levels) {
  Eigen::VectorXd n = Eigen::VectorXd::Zero(levels.size());
  for (std::size_t i = 0; i + 1 < tp.size(); ++i) {
    const double v = tp[i], p = tp[i + 1];
    if (!(p > v)) continue;
    for (Eigen::Index l = 0; l < levels.size(); ++l) {
      if (v < levels[l] && levels[l] <= p) n[l] += 1.0;
    }
  }
  return n;
}

Eigen::VectorXd level_crossings(const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>& levels,
                                double gate) {
  return level_crossings(turning_points(x, gate), levels);
}

RangeHistogram range_histogram(const std::vector<RainflowCycle>& cycles, const Eigen::Ref<const Eigen::VectorXd>& edges) {
  if (edges.size() < 2) throw std::invalid_argument("range histogram: needs at least two bin edges");
  for (Eigen::Index i = 1; i < edges.size(); ++i) {
    if (!(edges[i] > edges[i - 1])) throw std::invalid_argument("range histogram: edge " + std::to_string(i) + " does not ascend");
  }
  RangeHistogram h{edges, Eigen::VectorXd::Zero(edges.size() - 1)};
  const double* first = edges.data();
  const double* last = edges.data() + edges.size();
  for (const auto& c : cycles) {
    if (c.range < edges[0] || c.range > edges[edges.size() - 1]) continue;
    auto bin = std::upper_bound(first, last, c.range) - first - 1;
    bin = std::min<std::ptrdiff_t>(bin, edges.size() - 2);
    h.counts[bin] += c.count;
  }
  return h;
}

}  // namespace rigdrive::signal
