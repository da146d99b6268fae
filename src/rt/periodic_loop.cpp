#include "rigdrive/rt/periodic_loop.hpp"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <time.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace rigdrive::rt {

namespace {

timespec to_timespec(std::int64_t ns) noexcept {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(ns / 1000000000);
  ts.tv_nsec = static_cast<long>(ns % 1000000000);
  return ts;
}

// Touch the stack the loop will use, so its pages are mapped (and, with mlockall, locked) before
// the first tick instead of faulting in the middle of one.
__attribute__((noinline)) void prefault_stack(std::size_t bytes) {
  constexpr std::size_t chunk = 4096;
  volatile unsigned char buffer[chunk];
  for (std::size_t i = 0; i < chunk; i += 64) buffer[i] = 0;
  if (bytes > chunk) prefault_stack(bytes - chunk);
  (void)buffer[0];
}

}  // namespace

PeriodicLoop::PeriodicLoop(LoopOptions options, TickHandler& handler) : options_(options), handler_(handler) {
  if (options_.period_ns <= 0) throw std::invalid_argument("PeriodicLoop: period must be > 0 ns");
  if (options_.priority < 0 || options_.priority > 99) {
    throw std::invalid_argument("PeriodicLoop: SCHED_FIFO priority must be 0..99");
  }
}

PeriodicLoop::~PeriodicLoop() {
  request_stop();
  join();
}

void PeriodicLoop::start() {
  if (thread_.joinable()) throw std::logic_error("PeriodicLoop: already started");
  stop_.store(false);
  running_.store(true, std::memory_order_release);
  thread_ = std::thread([this] {
    promote();
    promoted_.store(true, std::memory_order_release);
    promoted_.notify_all();
    run();
    running_.store(false, std::memory_order_release);
  });
  promoted_.wait(false, std::memory_order_acquire);
}

void PeriodicLoop::join() {
  if (thread_.joinable()) thread_.join();
}

void PeriodicLoop::promote() {
  if (options_.cpu >= 0) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(static_cast<unsigned>(options_.cpu), &set);
    const int rc = pthread_setaffinity_np(pthread_self(), sizeof(set), &set);
    setup_.pinned = rc == 0;
    if (rc != 0) setup_.messages.push_back("RT loop: cannot pin to CPU " + std::to_string(options_.cpu) + ": " + std::strerror(rc));
  }
  if (options_.priority > 0) {
    sched_param param{};
    param.sched_priority = options_.priority;
    const int rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &param);
    setup_.fifo = rc == 0;
    if (rc != 0) {
      setup_.messages.push_back("RT loop: SCHED_FIFO priority " + std::to_string(options_.priority) +
                                " not permitted (" + std::strerror(rc) +
                                "); running at normal priority. Grant CAP_SYS_NICE or LimitRTPRIO.");
    }
  }
  if (options_.lock_memory) {
    if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0) {
      setup_.memory_locked = true;
    } else {
      setup_.messages.push_back(std::string("RT loop: mlockall failed (") + std::strerror(errno) +
                                "); pages may fault during ticks. Grant CAP_IPC_LOCK or LimitMEMLOCK=infinity.");
    }
  }
  prefault_stack(options_.prefault_stack_bytes);
}

void PeriodicLoop::run() noexcept {
  const std::int64_t period = options_.period_ns;
  std::int64_t deadline = monotonic_now_ns() + period;
  std::uint64_t index = 0;
  std::uint64_t skipped = 0;
  while (!stop_.load(std::memory_order_relaxed)) {
    const timespec ts = to_timespec(deadline);
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
    }
    const std::int64_t wake = monotonic_now_ns();
    stats_.record_wakeup(wake - deadline);
    last_wake_ns_.store(wake, std::memory_order_relaxed);
    TickContext ctx;
    ctx.period_index = index;
    ctx.deadline_ns = deadline;
    ctx.wake_ns = wake;
    ctx.skipped = skipped;
    handler_.on_tick(ctx);
    deadline += period;
    ++index;
    skipped = 0;
    const std::int64_t done = monotonic_now_ns();
    if (done >= deadline) {
      // Overrun: skip the deadlines already past instead of running them back to back.
      const std::int64_t behind = (done - deadline) / period + 1;
      skipped = static_cast<std::uint64_t>(behind);
      deadline += behind * period;
      index += skipped;
      stats_.record_overrun(skipped);
    }
  }
}

}  // namespace rigdrive::rt
