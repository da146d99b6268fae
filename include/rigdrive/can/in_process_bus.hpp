#pragma once
// A CAN bus between threads of one process: every frame one endpoint sends is delivered to every
// other endpoint whose filters accept it, in send order, like a broadcast bus (and like SocketCAN
// with loopback on and own messages off). Used by the tests and by the embedded demo on machines
// without CAN.
//
// Each endpoint owns a fixed ring allocated when it opens; a full ring drops the frame and counts
// it in rx_dropped, like the kernel's socket queue. A mutex guards delivery: short critical
// sections, but not lock-free, so this bus is for tests and demos, not for a rig's RT loop.

#include "rigdrive/can/bus.hpp"

#include <memory>
#include <string>
#include <vector>

namespace rigdrive::can {

class InProcessBus {
 public:
  explicit InProcessBus(std::string name = "inproc0", std::size_t queue_depth = 4096);
  ~InProcessBus();
  InProcessBus(const InProcessBus&) = delete;
  InProcessBus& operator=(const InProcessBus&) = delete;

  // A new endpoint on this bus. Endpoints may outlive the InProcessBus object (they share its
  // state). `queue_depth` 0 takes the bus's default.
  std::unique_ptr<Bus> open(std::vector<FrameFilter> filters = {}, std::size_t queue_depth = 0);

  // Takes the bus down (sends and receives return bus_down, state() is down) or up again,
  // as `ip link set vcan0 down` does to a SocketCAN interface.
  void set_down(bool down);

  struct Shared;

 private:
  std::shared_ptr<Shared> shared_;
};

}  // namespace rigdrive::can
