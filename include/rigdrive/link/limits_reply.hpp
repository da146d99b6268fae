#pragma once
// The control socket's `limits` request: the daemon tells a client the limits it checks every
// drive against, so a campaign on the daemon sizes its noise and checks its drives against the
// rig it plays on without a copy of the daemon's configuration.
//
//   client  limits
//   daemon  limits rate_hz=204.8 ramp_in_s=2 ramp_out_s=2 actuator=LEFT_Z,1,-0.08,0.08,1,100,0 ...
//
// One `actuator=` field per actuator: name, node, stroke_min_m, stroke_max_m, max_velocity_m_s,
// max_acceleration_m_s2, hold_position_m, numbers in their shortest exact text. A name's space,
// comma, '%' and control bytes travel as %XX. At most 32 actuators keep the line under 4096 bytes.

#include "rigdrive/rig/rig_config.hpp"

#include <string>

namespace rigdrive::link {

std::string limits_reply(const rig::RigConfig& rig);

// The rig a reply describes: rate, ramps and actuators (the fields the drive check uses); every
// other field keeps its default. Throws std::runtime_error on a line that is not a limits reply.
rig::RigConfig parse_limits_reply(const std::string& line);

}  // namespace rigdrive::link
