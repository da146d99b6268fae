#pragma once
// The host's end of the rig's bus, as the daemon gets it from whoever opened the bus
// (apps/rigdrived: SocketCAN on the rig's interface, or sim::embedded_trailer, an in-process bus
// with the simulated rig on the other end), so the daemon itself needs no simulator.

#include "rigdrive/can/bus.hpp"

#include <chrono>
#include <memory>

namespace rigdrive::can {

struct RigBus {
  std::unique_ptr<Bus> host;          // opened with host_filters()
  std::shared_ptr<void> keep_alive;   // what answers on the other end, when it lives in this process
  // The other end is a thread of this process at normal priority (a simulator): on a loaded
  // machine it answers late, and in realtime pacing late is lost. Its answers are the rig's, so
  // the session waits for them (lockstep) whatever the pacing says, and both heartbeat watches
  // get heartbeat_slack more time.
  bool answers_in_process = false;
  std::chrono::nanoseconds heartbeat_slack{0};
};

}  // namespace rigdrive::can
