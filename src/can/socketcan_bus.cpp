#include "rigdrive/can/socketcan_bus.hpp"

#include "rigdrive/rt/clock.hpp"

#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <ctime>
#include <stdexcept>

namespace rigdrive::can {
namespace {

// Error classes we subscribe to. CAN_ERR_PROT and CAN_ERR_BUSERROR (bus errors) are left out on
// purpose: a disturbed bus raises one per bad frame and would flood the RT loop.
constexpr can_err_mask_t error_mask =
    CAN_ERR_TX_TIMEOUT | CAN_ERR_CRTL | CAN_ERR_BUSOFF | CAN_ERR_RESTARTED;

std::string errno_text(int err) { return std::strerror(err); }

timespec to_timespec(std::chrono::nanoseconds d) noexcept {
  if (d.count() < 0) d = std::chrono::nanoseconds::zero();
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(d.count() / 1'000'000'000);
  ts.tv_nsec = static_cast<long>(d.count() % 1'000'000'000);
  return ts;
}

// Waits for `events` on fd until `deadline` (monotonic). Returns 1 ready, 0 timeout, -1 error.
int wait_for(int fd, short events, std::chrono::nanoseconds deadline) noexcept {
  for (;;) {
    const std::chrono::nanoseconds left = deadline - rt::monotonic_now();
    if (left <= std::chrono::nanoseconds::zero()) return 0;
    pollfd p{fd, events, 0};
    const timespec ts = to_timespec(left);
    const int r = ppoll(&p, 1, &ts, nullptr);
    if (r > 0) return 1;
    if (r == 0) return 0;
    if (errno != EINTR) return -1;
  }
}

}  // namespace

SocketCanBus::SocketCanBus(const SocketCanOptions& options) : interface_(options.interface) {
  if (interface_.empty() || interface_.size() >= IFNAMSIZ) {
    throw std::runtime_error("CAN interface name '" + interface_ + "' is empty or longer than " +
                             std::to_string(IFNAMSIZ - 1) + " characters");
  }
  fd_ = ::socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (fd_ < 0) {
    const int err = errno;
    std::string text = "socket(PF_CAN) failed: " + errno_text(err);
    if (err == EAFNOSUPPORT || err == EPROTONOSUPPORT) {
      text += ": this kernel has no CAN support (modprobe can can_raw vcan, or run the vcan tests "
              "in QEMU with tests/vm/run-vcan-tests)";
    }
    throw std::runtime_error(text);
  }
  try {
    const unsigned index = if_nametoindex(interface_.c_str());
    if (index == 0) {
      throw std::runtime_error("CAN interface '" + interface_ + "' does not exist (" +
                               errno_text(errno) + "); for a virtual bus: ip link add dev " +
                               interface_ + " type vcan && ip link set up " + interface_);
    }
    const auto set = [&](int level, int opt, const void* value, socklen_t size, const char* what) {
      if (::setsockopt(fd_, level, opt, value, size) != 0) {
        throw std::runtime_error(std::string("setsockopt(") + what + ") on " + interface_ +
                                 " failed: " + errno_text(errno));
      }
    };
    if (!options.filters.empty()) {
      std::vector<can_filter> filters;
      for (const FrameFilter& f : options.filters) filters.push_back({f.id, f.mask | CAN_EFF_FLAG | CAN_RTR_FLAG});
      set(SOL_CAN_RAW, CAN_RAW_FILTER, filters.data(),
          static_cast<socklen_t>(filters.size() * sizeof(can_filter)), "CAN_RAW_FILTER");
    }
    const can_err_mask_t err_mask = options.error_frames ? error_mask : 0;
    set(SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &err_mask, sizeof err_mask, "CAN_RAW_ERR_FILTER");
    const int own = options.receive_own_messages ? 1 : 0;
    set(SOL_CAN_RAW, CAN_RAW_RECV_OWN_MSGS, &own, sizeof own, "CAN_RAW_RECV_OWN_MSGS");
    const int one = 1;
    set(SOL_SOCKET, SO_TIMESTAMPNS, &one, sizeof one, "SO_TIMESTAMPNS");
    set(SOL_SOCKET, SO_RXQ_OVFL, &one, sizeof one, "SO_RXQ_OVFL");
    if (options.receive_buffer_bytes > 0) {
      set(SOL_SOCKET, SO_RCVBUF, &options.receive_buffer_bytes, sizeof(int), "SO_RCVBUF");
    }
    sockaddr_can addr{};
    addr.can_family = AF_CAN;
    addr.can_ifindex = static_cast<int>(index);
    if (::bind(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
      throw std::runtime_error("bind to CAN interface '" + interface_ + "' failed: " + errno_text(errno));
    }
    if (!interface_up()) state_.store(BusState::down);
  } catch (...) {
    ::close(fd_);
    throw;
  }
}

bool SocketCanBus::interface_up() const noexcept {
  ifreq ifr{};
  std::memcpy(ifr.ifr_name, interface_.c_str(), std::min(interface_.size() + 1, sizeof ifr.ifr_name));
  ifr.ifr_name[sizeof ifr.ifr_name - 1] = '\0';
  return ::ioctl(fd_, SIOCGIFFLAGS, &ifr) != 0 || (ifr.ifr_flags & IFF_UP) != 0;
}

SocketCanBus::~SocketCanBus() {
  if (fd_ >= 0) ::close(fd_);
}

IoResult SocketCanBus::fail(int err) noexcept {
  last_errno_.store(err, std::memory_order_relaxed);
  if (err == ENETDOWN || err == ENODEV || err == ENXIO) {
    state_.store(BusState::down, std::memory_order_relaxed);
    return IoResult::bus_down;
  }
  return IoResult::error;
}

IoResult SocketCanBus::send(const Frame& frame, std::chrono::nanoseconds timeout) noexcept {
  can_frame cf{};
  cf.can_id = frame.id & CAN_SFF_MASK;
  cf.len = frame.dlc > 8 ? 8 : frame.dlc;
  std::memcpy(cf.data, frame.data.data(), cf.len);
  const std::chrono::nanoseconds deadline = rt::monotonic_now() + timeout;
  bool waited = false;
  for (;;) {
    const ssize_t n = ::write(fd_, &cf, sizeof cf);
    if (n == static_cast<ssize_t>(sizeof cf)) {
      frames_sent_.fetch_add(1, std::memory_order_relaxed);
      // A successful send shows the interface is up again after a down.
      BusState expected = BusState::down;
      state_.compare_exchange_strong(expected, BusState::active, std::memory_order_relaxed);
      return IoResult::ok;
    }
    const int err = n < 0 ? errno : EIO;
    if (err == EINTR) continue;
    if (err != ENOBUFS && err != EAGAIN) return fail(err);
    // The device queue is full: wait until the socket is writable again instead of spinning.
    // (ENOBUFS does not always raise POLLOUT promptly on CAN; ppoll's timeout bounds the wait.)
    if (!waited) {
      tx_queue_full_.fetch_add(1, std::memory_order_relaxed);
      waited = true;
    }
    const int r = wait_for(fd_, POLLOUT, deadline);
    if (r < 0) return fail(errno);
    if (r == 0 && rt::monotonic_now() >= deadline) {
      tx_timeouts_.fetch_add(1, std::memory_order_relaxed);
      return IoResult::timeout;
    }
  }
}

IoResult SocketCanBus::receive(Frame& frame, std::chrono::nanoseconds timeout) noexcept {
  const std::chrono::nanoseconds deadline = rt::monotonic_now() + timeout;
  for (;;) {
    can_frame cf{};
    iovec iov{&cf, sizeof cf};
    alignas(cmsghdr) char control[CMSG_SPACE(sizeof(timespec)) + CMSG_SPACE(sizeof(std::uint32_t))];
    msghdr msg{};
    msg.msg_iov = &iov;
    msg.msg_iovlen = 1;
    msg.msg_control = control;
    msg.msg_controllen = sizeof control;
    const ssize_t n = ::recvmsg(fd_, &msg, 0);
    if (n < 0) {
      const int err = errno;
      if (err == EINTR) continue;
      if (err != EAGAIN && err != EWOULDBLOCK) return fail(err);
      const int r = wait_for(fd_, POLLIN, deadline);
      if (r < 0) return fail(errno);
      if (r == 0) return IoResult::timeout;
      continue;
    }
    if (n != static_cast<ssize_t>(sizeof cf)) continue;  // not a classic frame (CAN FD off)
    std::int64_t stamp = 0;
    for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c != nullptr; c = CMSG_NXTHDR(&msg, c)) {
      if (c->cmsg_level != SOL_SOCKET) continue;
      if (c->cmsg_type == SO_TIMESTAMPNS) {
        timespec ts{};
        std::memcpy(&ts, CMSG_DATA(c), sizeof ts);
        stamp = static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
      } else if (c->cmsg_type == SO_RXQ_OVFL) {
        std::uint32_t dropped = 0;  // cumulative count of this socket's queue overflows
        std::memcpy(&dropped, CMSG_DATA(c), sizeof dropped);
        rx_dropped_.store(dropped, std::memory_order_relaxed);
      }
    }
    if ((cf.can_id & CAN_ERR_FLAG) != 0) {
      handle_error_frame(cf.can_id, cf.data);
      continue;
    }
    if ((cf.can_id & (CAN_EFF_FLAG | CAN_RTR_FLAG)) != 0) continue;  // not protocol traffic
    frame.id = cf.can_id & CAN_SFF_MASK;
    frame.dlc = cf.len > 8 ? 8 : cf.len;
    frame.data = {};
    std::memcpy(frame.data.data(), cf.data, frame.dlc);
    frame.timestamp_ns = stamp;
    frames_received_.fetch_add(1, std::memory_order_relaxed);
    // A frame queued before the interface went down is still read after it: only the interface's
    // own flag says it is up again (one ioctl, and only while down).
    if (state_.load(std::memory_order_relaxed) == BusState::down && interface_up()) {
      BusState expected = BusState::down;
      state_.compare_exchange_strong(expected, BusState::active, std::memory_order_relaxed);
    }
    return IoResult::ok;
  }
}

void SocketCanBus::handle_error_frame(std::uint32_t can_id, const std::uint8_t* data) noexcept {
  error_frames_.fetch_add(1, std::memory_order_relaxed);
  if ((can_id & CAN_ERR_BUSOFF) != 0) {
    state_.store(BusState::bus_off, std::memory_order_relaxed);
    bus_off_events_.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  if ((can_id & CAN_ERR_RESTARTED) != 0) {
    state_.store(BusState::active, std::memory_order_relaxed);
    return;
  }
  if ((can_id & CAN_ERR_CRTL) != 0) {
    const std::uint8_t ctrl = data[1];
    if ((ctrl & (CAN_ERR_CRTL_RX_PASSIVE | CAN_ERR_CRTL_TX_PASSIVE)) != 0) {
      state_.store(BusState::error_passive, std::memory_order_relaxed);
      error_passive_events_.fetch_add(1, std::memory_order_relaxed);
    } else if ((ctrl & (CAN_ERR_CRTL_RX_WARNING | CAN_ERR_CRTL_TX_WARNING)) != 0) {
      state_.store(BusState::error_warning, std::memory_order_relaxed);
    } else if ((ctrl & CAN_ERR_CRTL_ACTIVE) != 0) {
      state_.store(BusState::active, std::memory_order_relaxed);
    }
  }
}

BusStatistics SocketCanBus::statistics() const noexcept {
  BusStatistics s;
  s.frames_sent = frames_sent_.load(std::memory_order_relaxed);
  s.frames_received = frames_received_.load(std::memory_order_relaxed);
  s.rx_dropped = rx_dropped_.load(std::memory_order_relaxed);
  s.tx_queue_full = tx_queue_full_.load(std::memory_order_relaxed);
  s.tx_timeouts = tx_timeouts_.load(std::memory_order_relaxed);
  s.error_frames = error_frames_.load(std::memory_order_relaxed);
  s.bus_off_events = bus_off_events_.load(std::memory_order_relaxed);
  s.error_passive_events = error_passive_events_.load(std::memory_order_relaxed);
  s.last_errno = last_errno_.load(std::memory_order_relaxed);
  return s;
}

}  // namespace rigdrive::can
