#pragma once
// Wakes one non-RT consumer from the RT loop: an eventfd the RT side signals after it has pushed
// into a hand-off, and the consumer waits on with a timeout (so it still sees its stop flag, and
// still publishes status while the loop is stalled). The consumer sleeps instead of polling the
// hand-off every few milliseconds, and it hears of a new item within the tick that made it.
//
// RT-safe: signal() is one non-blocking write(2) on the eventfd (counter add, never waits).
// Consumer (one thread): wait_for(). Any thread: signal().

#include <chrono>

namespace rigdrive::rt {

class Wakeup {
 public:
  Wakeup();  // throws std::runtime_error when no eventfd can be made
  ~Wakeup();
  Wakeup(const Wakeup&) = delete;
  Wakeup& operator=(const Wakeup&) = delete;

  void signal() noexcept;
  // True when signalled since the last wait (clears it); false on timeout.
  bool wait_for(std::chrono::milliseconds timeout) noexcept;
  int fd() const noexcept { return fd_; }

 private:
  int fd_ = -1;
};

}  // namespace rigdrive::rt
