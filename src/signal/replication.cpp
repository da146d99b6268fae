#include "rigdrive/signal/replication.hpp"

#include "rigdrive/signal/crossings.hpp"
#include "rigdrive/signal/damage.hpp"
#include "rigdrive/signal/metrics.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace rigdrive::signal {

namespace {
double ratio(double num, double den) {
  if (den != 0.0) return num / den;
  return num == 0.0 ? 1.0 : std::numeric_limits<double>::infinity();
}
}  // namespace

std::vector<ChannelReplication> compare_replication(const Eigen::Ref<const Eigen::MatrixXd>& desired,
                                                    const Eigen::Ref<const Eigen::MatrixXd>& achieved,
                                                    const ReplicationOptions& o) {
  if (desired.rows() != achieved.rows() || desired.cols() != achieved.cols()) {
    throw std::invalid_argument("replication: desired is " + std::to_string(desired.rows()) + "x" +
                                std::to_string(desired.cols()) + ", achieved " + std::to_string(achieved.rows()) + "x" +
                                std::to_string(achieved.cols()) + " (samples x channels)");
  }
  if (desired.rows() < 2) throw std::invalid_argument("replication: records need at least two samples");
  if (!(o.gate_fraction >= 0.0 && o.gate_fraction < 1.0)) throw std::invalid_argument("replication: gate fraction must lie in [0, 1)");
  if (o.crossing_levels < 1) throw std::invalid_argument("replication: at least one crossing level");
  const Eigen::VectorXd rd = rms(desired), ra = rms(achieved), m = rms_error_ratio(desired, achieved);
  std::vector<ChannelReplication> out(static_cast<std::size_t>(desired.cols()));
  for (Eigen::Index c = 0; c < desired.cols(); ++c) {
    auto& r = out[static_cast<std::size_t>(c)];
    const auto d = desired.col(c);
    const auto a = achieved.col(c);
    r.rms_desired = rd[c];
    r.rms_achieved = ra[c];
    r.rms_ratio = ratio(ra[c], rd[c]);
    r.error_ratio = m[c];
    r.max_ratio = ratio(a.maxCoeff(), d.maxCoeff());
    r.min_ratio = ratio(a.minCoeff(), d.minCoeff());
    const Eigen::VectorXd dc = d.array() - d.mean(), ac = a.array() - a.mean();
    const double norm = dc.norm() * ac.norm();
    r.correlation = norm > 0.0 ? dc.dot(ac) / norm : std::numeric_limits<double>::quiet_NaN();
    const RainflowOptions rf{.gate = o.gate_fraction * (d.maxCoeff() - d.minCoeff()), .residue = o.residue};
    const std::vector<double> tpd = turning_points(d, rf.gate), tpa = turning_points(a, rf.gate);
    const Eigen::VectorXd dd = pseudo_damage(rainflow_turning_points(tpd, o.residue), o.exponents);
    const Eigen::VectorXd da = pseudo_damage(rainflow_turning_points(tpa, o.residue), o.exponents);
    r.damage_ratio.resize(dd.size());
    for (Eigen::Index e = 0; e < dd.size(); ++e) r.damage_ratio[e] = ratio(da[e], dd[e]);
    r.levels = crossing_levels(d.minCoeff(), d.maxCoeff(), o.crossing_levels);
    r.crossings_desired = level_crossings(tpd, r.levels);
    r.crossings_achieved = level_crossings(tpa, r.levels);
    const Eigen::VectorXd mean_level = Eigen::VectorXd::Constant(1, d.mean());
    r.mean_crossings_desired = level_crossings(tpd, mean_level)[0];
    r.mean_crossings_achieved = level_crossings(tpa, mean_level)[0];
  }
  return out;
}

}  // namespace rigdrive::signal
