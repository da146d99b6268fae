#pragma once
// How the host keeps time with the nodes: the one choice the rig's configuration, the daemon and
// the CAN session share.

#include <cstdint>

namespace rigdrive::can {

enum class Pacing : std::uint8_t {
  realtime,  // the period is the clock; an answer not there at the next tick is lost
  lockstep,  // wait for every answer of tick t (up to lockstep_timeout) before SYNC(t+1)
};

}  // namespace rigdrive::can
