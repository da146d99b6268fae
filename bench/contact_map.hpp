#pragma once
// Where a drive's tires fly on a simulated plant (bench_composite_iteration): per sample, and
// per actuator as a smooth map. Diagnostics: a rig does not see its tires this way.

#include "rigdrive/signal/time_history.hpp"
#include "rigdrive/sim/plant.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <vector>

namespace rigdrive::bench {

// Per sample: did any tire leave its pad during the period that ends at this sample's response?
inline std::vector<bool> liftoff_samples(sim::Plant& plant, const signal::TimeHistory& drive) {
  plant.reset();
  std::vector<double> sp(static_cast<std::size_t>(plant.actuators())), pos(sp.size()),
      resp(static_cast<std::size_t>(plant.responses()));
  std::vector<bool> off(static_cast<std::size_t>(drive.samples()), false);
  long before = plant.liftoff_substeps();
  for (Eigen::Index t = 0; t < drive.samples(); ++t) {
    for (std::size_t a = 0; a < sp.size(); ++a) sp[a] = drive(t, static_cast<Eigen::Index>(a));
    plant.step(sp, pos, resp);
    const long now = plant.liftoff_substeps();
    // step(t) reports the state at t, then integrates t -> t+1: the liftoff it counts shows at t+1.
    if (now > before && t + 1 < drive.samples()) off[static_cast<std::size_t>(t + 1)] = true;
    before = now;
  }
  return off;
}

// Per actuator, a smooth 0..1 map of where its tire is off its pad under `drive`: 1 in a flight,
// falling to 0 over `ramp` samples on each side (raised cosine).
inline Eigen::MatrixXd flight_map(sim::Plant& plant, const signal::TimeHistory& drive, Eigen::Index ramp) {
  plant.reset();
  const auto n = static_cast<std::size_t>(plant.actuators());
  std::vector<double> sp(n), pos(n), resp(static_cast<std::size_t>(plant.responses()));
  std::vector<long> before(n);
  for (std::size_t i = 0; i < n; ++i) before[i] = plant.tire_liftoff_substeps(static_cast<int>(i));
  Eigen::MatrixXd off = Eigen::MatrixXd::Zero(drive.samples(), drive.channels());
  for (Eigen::Index t = 0; t < drive.samples(); ++t) {
    for (std::size_t i = 0; i < n; ++i) sp[i] = drive(t, static_cast<Eigen::Index>(i));
    plant.step(sp, pos, resp);
    for (std::size_t i = 0; i < n; ++i) {
      const long now = plant.tire_liftoff_substeps(static_cast<int>(i));
      if (now > before[i] && t + 1 < drive.samples()) off(t + 1, static_cast<Eigen::Index>(i)) = 1.0;
      before[i] = now;
    }
  }
  Eigen::MatrixXd map = off;
  for (Eigen::Index ch = 0; ch < off.cols(); ++ch) {
    for (Eigen::Index t = 0; t < off.rows(); ++t) {
      if (off(t, ch) == 0.0) continue;
      for (Eigen::Index k = 1; k <= ramp; ++k) {
        const double w = 0.5 * (1.0 + std::cos(M_PI * static_cast<double>(k) / static_cast<double>(ramp + 1)));
        if (t - k >= 0) map(t - k, ch) = std::max(map(t - k, ch), w);
        if (t + k < off.rows()) map(t + k, ch) = std::max(map(t + k, ch), w);
      }
    }
  }
  return map;
}

}  // namespace rigdrive::bench
