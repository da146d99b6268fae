#pragma once
// The checks of a plant model's parameters, one wording for every model: a refusal names the
// model and the parameter as the model's file spells it ("trailer parameter axle.mass must be
// positive, is -1.000000"). Private to sim/.

#include "rigdrive/sim/components.hpp"

#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

namespace rigdrive::sim::detail {

class ParameterCheck {
 public:
  explicit ParameterCheck(std::string model) : model_(std::move(model)) {}

  void positive(double v, const std::string& name) const {
    if (!(v > 0) || !std::isfinite(v)) refuse(name + " must be positive, is " + std::to_string(v));
  }
  void non_negative(double v, const std::string& name) const {
    if (!(v >= 0) || !std::isfinite(v)) refuse(name + " must be zero or positive, is " + std::to_string(v));
  }
  // RK4 substeps per sample.
  void substeps(int n) const {
    if (n < 1 || n > 1000) refuse("substeps must be 1..1000, is " + std::to_string(n));
  }
  // The servo's limits, the tire's and the main spring's stiffness and the dampers, which every
  // model takes as they are (components.hpp).
  void components(const ServoParams& servo, const TireParams& tire, const SuspensionParams& suspension) const {
    positive(servo.bandwidth_hz, "servo.bandwidth_hz");
    positive(servo.max_velocity, "servo.max_velocity");
    positive(servo.stroke_limit, "servo.stroke_limit");
    positive(tire.stiffness, "tire.stiffness");
    non_negative(tire.damping, "tire.damping");
    positive(suspension.stiffness, "suspension.stiffness");
    non_negative(suspension.damping_compression, "suspension.damping_compression");
    non_negative(suspension.damping_rebound, "suspension.damping_rebound");
  }

 private:
  [[noreturn]] void refuse(const std::string& what) const {
    throw std::invalid_argument(model_ + " parameter " + what);
  }

  std::string model_;
};

}  // namespace rigdrive::sim::detail
