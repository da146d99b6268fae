#pragma once
// The baseline rig engineers use today: take the drive and clip it to the actuators' limits.
// Stroke is clamped; velocity and acceleration are limited sample by sample, and the velocity
// toward a stroke end is held to what the acceleration limit can still stop before that end, so
// the clipped drive passes the daemon's check too. The response of the clipped drive is whatever
// the rig makes of it: nothing here looks at the target.

#include "rigdrive/limits/actuator_limits.hpp"
#include "rigdrive/signal/time_history.hpp"

#include <vector>

namespace rigdrive::limits {

// `limits` in the drive's channel order. Throws std::invalid_argument for bad limits or a drive
// with NaN or Inf (naming the channel and sample).
signal::TimeHistory clip_drive(const signal::TimeHistory& drive, const std::vector<ActuatorLimits>& limits);

}  // namespace rigdrive::limits
