#pragma once
// A raw CAN socket (PF_CAN, SOCK_RAW, CAN_RAW) bound to one interface, done the way can-utils'
// candump and cangen do it:
// - explicit receive filters (CAN_RAW_FILTER), none = every frame;
// - controller error frames enabled with an explicit mask (CAN_RAW_ERR_FILTER: controller
//   problems, bus-off, restarted, TX timeout) that leaves out bus errors, which flood; they are
//   turned into state() (error-warning, error-passive, bus-off, back to active) and counted;
// - recvmsg with SO_TIMESTAMPNS (kernel receive time) and SO_RXQ_OVFL (the socket's cumulative
//   drop counter, reported as rx_dropped);
// - a non-blocking socket waited on with ppoll: ENOBUFS/EAGAIN on send waits for POLLOUT up to
//   the timeout instead of spinning; ENETDOWN (interface down) is reported as BusState::down and
//   IoResult::bus_down, not retried in a loop.

#include "rigdrive/can/bus.hpp"

#include <atomic>
#include <memory>
#include <string>
#include <vector>

namespace rigdrive::can {

struct SocketCanOptions {
  std::string interface = "can0";
  std::vector<FrameFilter> filters;  // none = receive every frame
  bool receive_own_messages = false;  // CAN_RAW_RECV_OWN_MSGS
  bool error_frames = true;           // subscribe to controller error frames (without bus errors)
  int receive_buffer_bytes = 0;       // SO_RCVBUF, 0 = kernel default
};

class SocketCanBus final : public Bus {
 public:
  // Opens and binds the socket. Throws std::runtime_error with the failing call and what to do,
  // e.g. "socket(PF_CAN) failed: Address family not supported by protocol: this kernel has no
  // CAN support ...", or "CAN interface 'vcan9' does not exist ...".
  explicit SocketCanBus(const SocketCanOptions& options);
  ~SocketCanBus() override;

  IoResult send(const Frame& frame, std::chrono::nanoseconds timeout) noexcept override;
  IoResult receive(Frame& frame, std::chrono::nanoseconds timeout) noexcept override;
  BusState state() const noexcept override { return state_.load(std::memory_order_relaxed); }
  BusStatistics statistics() const noexcept override;
  const std::string& name() const noexcept override { return interface_; }

  int native_handle() const noexcept { return fd_; }

 private:
  void handle_error_frame(std::uint32_t can_id, const std::uint8_t* data) noexcept;
  IoResult fail(int err) noexcept;
  // The interface's IFF_UP flag (true when it cannot be read: down is claimed only when seen).
  bool interface_up() const noexcept;

  std::string interface_;
  int fd_ = -1;
  std::atomic<BusState> state_{BusState::active};
  std::atomic<std::uint64_t> frames_sent_{0};
  std::atomic<std::uint64_t> frames_received_{0};
  std::atomic<std::uint64_t> rx_dropped_{0};
  std::atomic<std::uint64_t> tx_queue_full_{0};
  std::atomic<std::uint64_t> tx_timeouts_{0};
  std::atomic<std::uint64_t> error_frames_{0};
  std::atomic<std::uint64_t> bus_off_events_{0};
  std::atomic<std::uint64_t> error_passive_events_{0};
  std::atomic<int> last_errno_{0};
};

}  // namespace rigdrive::can
