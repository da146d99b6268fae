#pragma once
// Each actuator's limits as the daemon checks them before it arms (rig/drive_check.hpp): the
// same struct, rig::ActuatorConfig, so a drive computed here passes that check by
// construction. Used fields: name, stroke_min_m, stroke_max_m, max_velocity_m_s (on the first
// difference times the rate), max_acceleration_m_s2 (on the second difference times the rate
// squared), hold_position_m. Units are the drive's (the simulated rig's metres).

#include "rigdrive/rig/rig_config.hpp"
#include "rigdrive/signal/time_history.hpp"

#include <string>
#include <vector>

namespace rigdrive::limits {

using ActuatorLimits = rig::ActuatorConfig;

// One entry per drive channel, in the drive's channel order: by name when every drive channel
// names an actuator of the rig, else by position when the counts match. Throws
// std::invalid_argument saying which channel has no actuator.
std::vector<ActuatorLimits> limits_for_drive(const std::vector<signal::ChannelInfo>& drive_channels,
                                             const rig::RigConfig& rig);

// Checks each entry (stroke ordered and containing the hold position, velocity and acceleration
// limits positive and finite) and the count against `drives`. Throws std::invalid_argument naming
// the actuator and the field. A stroke that excludes the hold position is infeasible from the
// start: the rig stands at hold before every run, and no drive can begin there.
void validate_limits(const std::vector<ActuatorLimits>& limits, Eigen::Index drives);

// How close a drive comes to its limits, per actuator: the peak value over the limit (1 = at the
// limit, > 1 = over it) and where.
struct LimitUse {
  std::string actuator;
  double stroke = 0.0;        // max over samples of (x - hold) / (limit - hold), either side
  double velocity = 0.0;      // max |dx| fs / max_velocity
  double acceleration = 0.0;  // max |d2x| fs^2 / max_acceleration
  Eigen::Index stroke_sample = -1, velocity_sample = -1, acceleration_sample = -1;
  double worst() const;
};
std::vector<LimitUse> limit_use(const signal::TimeHistory& drive, const std::vector<ActuatorLimits>& limits);

// True when no sample exceeds any limit (the daemon's exact comparisons).
bool within_limits(const signal::TimeHistory& drive, const std::vector<ActuatorLimits>& limits);

// One line per actuator, e.g. "LF_Z: stroke 87 % (sample 1203), velocity 40 %, acceleration 12 %".
std::string describe(const std::vector<LimitUse>& use);

}  // namespace rigdrive::limits
