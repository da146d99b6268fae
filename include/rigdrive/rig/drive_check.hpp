#pragma once
// The checks a drive passes before the daemon arms (issue 6, "States and safety"): every sample
// finite, inside each actuator's stroke, within its velocity and acceleration limits (first and
// second differences at the sample rate), the ramps in and out within the same limits, the drive's
// rate equal to the rig's, and the bus load of the configuration under the protocol's limit.
//
// A refusal names the channel, the sample and the limit, with the value found, so the engineer can
// open the drive at that sample and see it.

#include "rigdrive/rig/rig_config.hpp"
#include "rigdrive/signal/time_history.hpp"

#include <optional>
#include <string>
#include <vector>

namespace rigdrive::rig {

struct DriveRefusal {
  std::string channel;   // drive channel (actuator) name, "" for whole-drive refusals
  long long sample = -1; // 0-based sample index, -1 when not about one sample
  std::string limit;     // "stroke_max_m", "max_velocity_m_s", "finite", "bus_load", ...
  double value = 0.0;    // what the drive has there
  double limit_value = 0.0;
  std::string message() const;  // one line naming all of the above
};

// Which drive column feeds which actuator: by name when every actuator's name is a drive channel,
// else by position when the counts match. Throws std::invalid_argument when neither works.
std::vector<Eigen::Index> map_drive_channels(const signal::TimeHistory& drive, const RigConfig& rig);

// The first violation found (channel by channel, sample by sample), or nullopt when the drive may
// be played. The rig configuration must have passed validate().
std::optional<DriveRefusal> check_drive(const signal::TimeHistory& drive, const RigConfig& rig);

}  // namespace rigdrive::rig
