#pragma once
// What the status line and a play's "done" line say about the last fault, and the "warning" line
// a play sends per response warning, as key=value fields a script splits on spaces:
//   last_fault=response_abort last_fault_tick=812 last_fault_channel=LEFT_SPINDLE_AZ
//   last_fault_unit=m/s^2 last_fault_sample=500 last_fault_value=61.25 last_fault_limit=50
//   warning channel=LEFT_SPINDLE_AZ unit=m/s^2 tick=790 sample=478 second=2.334 value=31.5 level=30
// Channels and actuators are named as the rig configuration names them; a field that does not
// apply to the fault (no node, no channel, outside PLAYING) is left out.

#include "rigdrive/daemon/playback_engine.hpp"
#include "rigdrive/daemon/recorder.hpp"
#include "rigdrive/rig/rig_config.hpp"

#include <string>

namespace rigdrive::daemon {

// " last_fault=CAUSE ..." (leading space), from the engine's latched fault.
std::string last_fault_fields(const EngineStatus& status, const rig::RigConfig& rig);

// "warning channel=... sample=... value=... level=..." (one line of a play's result).
std::string warning_line(const ResponseWarning& w, const rig::RigConfig& rig);

}  // namespace rigdrive::daemon
