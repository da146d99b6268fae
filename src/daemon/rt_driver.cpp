#include "rigdrive/daemon/rt_driver.hpp"

#include <cmath>

namespace rigdrive::daemon {

rt::LoopOptions loop_options(const rig::RigConfig& rig, bool lock_memory) {
  rt::LoopOptions o;
  o.period_ns = static_cast<std::int64_t>(std::llround(1e9 / rig.sample_rate_hz));
  o.priority = rig.rt_priority;
  o.cpu = rig.rt_cpu;
  o.lock_memory = lock_memory;
  return o;
}

}  // namespace rigdrive::daemon
