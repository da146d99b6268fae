#pragma once
// The periodic real-time loop: one thread that promotes itself (CPU affinity, SCHED_FIFO at the
// configured priority, memory locked, stack prefaulted) and then wakes on absolute deadlines of
// CLOCK_MONOTONIC (clock_nanosleep TIMER_ABSTIME), calling the handler once per period. A tick
// whose work ends after the next deadline is an overrun: it is counted and the loop skips ahead to
// the next deadline still in the future instead of bursting to catch up (ros2_control's
// sleeping policy); the handler is told how many periods were skipped.
//
// When SCHED_FIFO or mlockall is not permitted (no CAP_SYS_NICE / RLIMIT_RTPRIO, no CAP_IPC_LOCK),
// the loop runs anyway at normal priority and says so once, in RealtimeSetup::messages, which the
// daemon logs from its non-RT side.
//
// The loop itself makes no allocation, takes no lock and logs nothing between its first and last
// tick: only clock_gettime and clock_nanosleep. What the handler does is the handler's contract.

#include "rigdrive/rt/clock.hpp"
#include "rigdrive/rt/timing_stats.hpp"

#include <atomic>
#include <cstdint>
#include <string>
#include <thread>
#include <vector>

namespace rigdrive::rt {

struct LoopOptions {
  std::int64_t period_ns = 4882813;  // 204.8 Hz
  int priority = 80;                 // SCHED_FIFO 1..99; 0 = do not ask for SCHED_FIFO
  int cpu = -1;                      // pin to this CPU; -1 = no pinning
  // mlockall(MCL_CURRENT | MCL_FUTURE). Off for tests: under AddressSanitizer it would try to
  // lock the sanitizer's shadow memory.
  bool lock_memory = true;
  std::size_t prefault_stack_bytes = 256 * 1024;
};

// What the promotion obtained, filled in by the RT thread before its first tick.
struct RealtimeSetup {
  bool fifo = false;
  bool memory_locked = false;
  bool pinned = false;
  std::vector<std::string> messages;  // one line per thing not obtained, and why
};

struct TickContext {
  std::uint64_t period_index = 0;  // periods since the loop started (skipped ones included)
  std::int64_t deadline_ns = 0;    // CLOCK_MONOTONIC time this tick was due
  std::int64_t wake_ns = 0;        // when the thread actually woke
  std::uint64_t skipped = 0;       // periods skipped right before this tick (after an overrun)
};

class TickHandler {
 public:
  virtual ~TickHandler() = default;
  // Called on the RT thread once per period. Must be RT-safe.
  virtual void on_tick(const TickContext& tick) noexcept = 0;
};

class PeriodicLoop {
 public:
  PeriodicLoop(LoopOptions options, TickHandler& handler);
  ~PeriodicLoop();  // stops and joins
  PeriodicLoop(const PeriodicLoop&) = delete;
  PeriodicLoop& operator=(const PeriodicLoop&) = delete;

  // Starts the RT thread and returns once it has promoted itself (its setup is then readable).
  void start();
  // Asks the loop to stop after the current tick (any thread, async-signal-safe: one atomic store).
  void request_stop() noexcept { stop_.store(true, std::memory_order_relaxed); }
  void join();
  bool running() const noexcept { return running_.load(std::memory_order_acquire); }

  const RealtimeSetup& setup() const { return setup_; }
  const TimingStats& stats() const noexcept { return stats_; }
  // CLOCK_MONOTONIC time of the last tick's wake-up (any thread): the watchdog's evidence that
  // the loop is really ticking.
  std::int64_t last_wake_ns() const noexcept { return last_wake_ns_.load(std::memory_order_relaxed); }
  const LoopOptions& options() const noexcept { return options_; }

 private:
  void run() noexcept;
  void promote();

  LoopOptions options_;
  TickHandler& handler_;
  RealtimeSetup setup_;
  TimingStats stats_;
  std::thread thread_;
  std::atomic<bool> stop_{false};
  std::atomic<bool> running_{false};
  std::atomic<bool> promoted_{false};
  std::atomic<std::int64_t> last_wake_ns_{0};
};

}  // namespace rigdrive::rt
