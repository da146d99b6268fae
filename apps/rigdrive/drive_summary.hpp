#pragma once
// The table a rig engineer reads before playing a drive: per channel RMS and peaks of
// displacement, velocity and acceleration (central differences), to hold against the actuators'
// stroke, velocity and acceleration limits.

#include "rigdrive/signal/time_history.hpp"

#include <ostream>

namespace rigdrive::cli {

void print_drive_summary(std::ostream& out, const signal::TimeHistory& drive);

}  // namespace rigdrive::cli
