#pragma once
// The check a schedule passes before the rig moves: every drive entry, scaled by its level, goes
// through the daemon's drive check (finite, stroke, velocity, acceleration, ramp in from hold and
// out to hold, rate, bus load; a resume ramps in at any entry, a fault ramps out anywhere), and
// every pair of plays that follow each other in the plan is checked across its seam: back to back
// (last sample, then first) or through its join taper, against velocity and acceleration. So a
// scaled drive beyond a limit is refused at the start, never mid-run.

#include "rigdrive/rig/drive_check.hpp"
#include "rigdrive/rig/rig_config.hpp"
#include "rigdrive/schedule/plan.hpp"

#include <optional>
#include <string>

namespace rigdrive::schedule {

struct ScheduleRefusal {
  std::string entry;            // the entry's label and drive, "entry[1] (potholes.drv at level 0.8)"
  std::string seam;             // "" inside a drive, else where between two plays
  rig::DriveRefusal refusal; // channel, sample, limit, value
  std::string message() const;
};

// The first violation, or nullopt when the whole plan may be played. Throws ScheduleError when a
// drive cannot be read or does not fit the rig's channels. With `rows_dir`, each checked drive's
// rows (at its level) are written there for PlanStream: what plays is what was checked.
std::optional<ScheduleRefusal> check_plan(const Plan& plan, const rig::RigConfig& rig, const std::string& rows_dir = "");

}  // namespace rigdrive::schedule
