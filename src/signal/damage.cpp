#include "rigdrive/signal/damage.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace rigdrive::signal {

std::vector<double> default_damage_exponents() { return {3.0, 5.0, 8.0}; }

namespace {
void check_exponents(const std::vector<double>& exponents) {
  for (const double b : exponents) {
    if (!(b > 0.0) || !std::isfinite(b)) throw std::invalid_argument("pseudo-damage: exponent " + std::to_string(b) + " is not a positive number");
  }
}
}  // namespace

Eigen::VectorXd pseudo_damage(const std::vector<RainflowCycle>& cycles, const std::vector<double>& exponents) {
  check_exponents(exponents);
  Eigen::VectorXd d = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(exponents.size()));
  for (std::size_t e = 0; e < exponents.size(); ++e) {
    for (const auto& c : cycles) d[static_cast<Eigen::Index>(e)] += c.count * std::pow(c.range, exponents[e]);
  }
  return d;
}

Eigen::MatrixXd pseudo_damage(const Eigen::Ref<const Eigen::MatrixXd>& x, const std::vector<double>& exponents,
                              const RainflowOptions& options) {
  check_exponents(exponents);
  Eigen::MatrixXd d(static_cast<Eigen::Index>(exponents.size()), x.cols());
  for (Eigen::Index c = 0; c < x.cols(); ++c) d.col(c) = pseudo_damage(rainflow(x.col(c), options), exponents);
  return d;
}

Eigen::MatrixXd damage_ratio(const Eigen::Ref<const Eigen::MatrixXd>& desired, const Eigen::Ref<const Eigen::MatrixXd>& achieved,
                             const std::vector<double>& exponents, const RainflowOptions& options) {
  if (desired.cols() != achieved.cols()) {
    throw std::invalid_argument("damage ratio: " + std::to_string(desired.cols()) + " desired channels but " +
                                std::to_string(achieved.cols()) + " achieved");
  }
  const Eigen::MatrixXd dd = pseudo_damage(desired, exponents, options);
  const Eigen::MatrixXd da = pseudo_damage(achieved, exponents, options);
  Eigen::MatrixXd r(dd.rows(), dd.cols());
  for (Eigen::Index i = 0; i < r.size(); ++i) {
    if (dd(i) > 0.0) r(i) = da(i) / dd(i);
    else r(i) = da(i) > 0.0 ? std::numeric_limits<double>::infinity() : 1.0;
  }
  return r;
}

std::vector<double> parse_damage_exponents(const std::string& list) {
  std::vector<double> out;
  std::size_t start = 0;
  while (start <= list.size()) {
    const std::size_t comma = std::min(list.find(',', start), list.size());
    const std::string item = list.substr(start, comma - start);
    std::size_t used = 0;
    double b = 0.0;
    try {
      b = std::stod(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (item.empty() || used != item.size() || !(b > 0.0) || !std::isfinite(b)) {
      throw std::invalid_argument("damage exponents '" + list + "': '" + item + "' is not a positive number");
    }
    out.push_back(b);
    start = comma + 1;
  }
  return out;
}

}  // namespace rigdrive::signal
