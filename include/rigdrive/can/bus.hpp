#pragma once
// The bus as the host and the simulated nodes see it: send a frame, receive one with a timeout,
// and read the bus state and counters. Two implementations: SocketCanBus (a raw CAN socket on a
// real or virtual interface) and InProcessBus endpoints (threads of one process, for tests and
// for the embedded demo on machines without CAN).
//
// Real-time contract of every implementation: send() and receive() never allocate and never
// throw; errors come back as IoResult values. state() and statistics() read atomics and may be
// called from any thread. Opening a bus (constructors, factories) may allocate and throws with a
// message that says what to do.

#include "rigdrive/can/frame.hpp"

#include <chrono>
#include <cstdint>
#include <string>
#include <string_view>

namespace rigdrive::can {

enum class IoResult : std::uint8_t {
  ok,
  timeout,   // nothing received / transmit queue still full when the timeout ran out
  bus_down,  // the interface is down (ENETDOWN) or the in-process bus was taken down
  error,     // any other failure of the system call; see Bus::statistics().last_errno
};
std::string_view to_string(IoResult r) noexcept;

// Error states of a CAN controller as ISO 11898 defines them, plus "down" (interface not up).
// The daemon acts on them: error_passive is a warning, bus_off and down are faults.
enum class BusState : std::uint8_t { active, error_warning, error_passive, bus_off, down };
std::string_view to_string(BusState s) noexcept;

// Receive filter: a frame passes when (frame.id & mask) == (id & mask). No filters = all frames.
struct FrameFilter {
  std::uint32_t id = 0;
  std::uint32_t mask = 0;
  bool accepts(std::uint32_t frame_id) const noexcept { return (frame_id & mask) == (id & mask); }
};

struct BusStatistics {
  std::uint64_t frames_sent = 0;
  std::uint64_t frames_received = 0;
  std::uint64_t rx_dropped = 0;      // frames lost because the receive queue overflowed
  std::uint64_t tx_queue_full = 0;   // sends that had to wait for room (ENOBUFS -> POLLOUT)
  std::uint64_t tx_timeouts = 0;     // sends given up because the queue stayed full
  std::uint64_t error_frames = 0;    // controller error frames seen (SocketCAN)
  std::uint64_t bus_off_events = 0;
  std::uint64_t error_passive_events = 0;
  int last_errno = 0;                // errno of the last IoResult::error or bus_down
};

class Bus {
 public:
  virtual ~Bus() = default;
  Bus() = default;
  Bus(const Bus&) = delete;
  Bus& operator=(const Bus&) = delete;

  // Queues `frame` for transmission; waits up to `timeout` for room when the queue is full.
  // RT-safe: no allocation, no lock on SocketCAN.
  virtual IoResult send(const Frame& frame, std::chrono::nanoseconds timeout) noexcept = 0;
  // Waits up to `timeout` (0 = poll) for the next data frame that passes the filters. Error
  // frames are consumed here and turned into state() and statistics(), never returned.
  virtual IoResult receive(Frame& frame, std::chrono::nanoseconds timeout) noexcept = 0;
  virtual BusState state() const noexcept = 0;
  virtual BusStatistics statistics() const noexcept = 0;
  // Interface name ("vcan0", "can0", or the in-process bus's name).
  virtual const std::string& name() const noexcept = 0;
};

}  // namespace rigdrive::can
