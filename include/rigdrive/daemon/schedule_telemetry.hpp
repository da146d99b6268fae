#pragma once
// A schedule's progress as the LCM message RIGDRIVE_SCHEDULE (lcmtypes/schedule_t.lcm). Non-RT.

#include "rigdrive/daemon/schedule_job.hpp"

#include <rigdrive_lcm/schedule_t.hpp>

#include <cstdint>

namespace rigdrive::daemon {

inline constexpr const char* schedule_channel = "RIGDRIVE_SCHEDULE";

rigdrive_lcm::schedule_t to_message(const ScheduleSnapshot& s, std::int64_t utime_us);

}  // namespace rigdrive::daemon
