#pragma once
// The trailer axle (the paper's plant, rigdrive-sim's default) on an in-process bus, its nodes
// answering on a thread of this process as the rig's do: `rigdrived --sim` and the daemon's
// tests play to it through the same daemon as a real rig.

#include "rigdrive/can/rig_bus.hpp"
#include "rigdrive/rig/rig_config.hpp"

namespace rigdrive::sim {

// The nodes run until the returned bus's keep_alive goes. Their host-heartbeat watch gets
// lockstep_timeout_s + 1 s more time (a host waiting in lockstep sends none for that long), the
// same slack as the bus's heartbeat_slack. Throws std::runtime_error unless the configuration has
// the trailer's 2 actuators and 2 responses.
can::RigBus embedded_trailer(const rig::RigConfig& rig);

}  // namespace rigdrive::sim
