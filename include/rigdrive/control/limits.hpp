#pragma once
// Actuator limits, and the check every drive passes before it plays: stroke, velocity and
// acceleration per channel, and NaN/Inf. A violation names the channel, the sample and the limit,
// so the engineer knows what to change.

#include "rigdrive/signal/time_history.hpp"

#include <optional>
#include <string>
#include <vector>

namespace rigdrive::control {

struct ActuatorLimits {
  double stroke = 0.1;         // |x| <= stroke [drive unit, m]
  double velocity = 1.0;       // |dx/dt| <= velocity [m/s], central difference
  double acceleration = 100.0; // |d2x/dt2| <= acceleration [m/s^2], second difference
};

struct LimitViolation {
  Eigen::Index channel = 0;
  Eigen::Index sample = 0;
  std::string limit;  // "stroke", "velocity", "acceleration", "finite"
  double value = 0.0;
  double allowed = 0.0;
  std::string channel_name;
  std::string describe() const;
};

// The first violation in sample order, channel by channel; nullopt when the drive is inside
// every limit. `limits` holds one entry per channel, or one for all.
std::optional<LimitViolation> check_limits(const signal::TimeHistory& drive, const std::vector<ActuatorLimits>& limits);

// Thrown when a drive must not play.
class LimitError : public std::runtime_error {
 public:
  explicit LimitError(LimitViolation v) : std::runtime_error(v.describe()), violation_(std::move(v)) {}
  const LimitViolation& violation() const { return violation_; }

 private:
  LimitViolation violation_;
};

}  // namespace rigdrive::control
