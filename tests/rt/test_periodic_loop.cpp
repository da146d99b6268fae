// The periodic loop: ticks on time, counts an overrun and skips ahead, and allocates nothing
// between its first and last tick (a counting operator new in this test binary).
#include "rigdrive/rt/handoff.hpp"
#include "rigdrive/rt/periodic_loop.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <new>
#include <thread>

#include "allocation_counter.hpp"

using namespace rigdrive::rt;

namespace {

struct Sample {
  std::uint64_t index;
  double value[16];
};

class CountingHandler : public TickHandler {
 public:
  explicit CountingHandler(int ticks) : ticks_(ticks), out_(64) {}
  void on_tick(const TickContext& tick) noexcept override {
    if (seen_ == 0) allocations_at_first_tick_ = thread_allocations;
    ++seen_;
    skipped_total_ += tick.skipped;
    if (tick.skipped > 0) ++ticks_after_skip_;
    if (stall_at_ >= 0 && seen_ == stall_at_ + 1) {
      skipped_after_stall_ = tick.skipped;
      deadline_after_stall_ = tick.deadline_ns;
    }
    Sample s{};
    s.index = tick.period_index;
    out_.push(s);  // fills up and overflows: the overflow path must not allocate either
    if (stall_at_ >= 0 && seen_ == stall_at_) {
      std::this_thread::sleep_for(std::chrono::nanoseconds(stall_ns_));
      stall_end_ns_ = monotonic_now_ns();
    }
    if (seen_ >= ticks_) {
      allocations_at_last_tick_ = thread_allocations;
      loop_->request_stop();
    }
  }
  int ticks_;
  int seen_ = 0;
  int stall_at_ = -1;
  std::int64_t stall_ns_ = 0;
  std::uint64_t skipped_total_ = 0;
  std::uint64_t skipped_after_stall_ = 0;
  std::int64_t deadline_after_stall_ = 0;
  std::int64_t stall_end_ns_ = 0;
  int ticks_after_skip_ = 0;
  std::uint64_t allocations_at_first_tick_ = 0;
  std::uint64_t allocations_at_last_tick_ = 0;
  Handoff<Sample> out_;
  PeriodicLoop* loop_ = nullptr;
};

LoopOptions test_options(std::int64_t period_ns) {
  LoopOptions o;
  o.period_ns = period_ns;
  o.priority = 0;          // tests run unprivileged too; the daemon asks for SCHED_FIFO
  o.lock_memory = false;   // never mlockall under the sanitizers
  return o;
}

}  // namespace

TEST(PeriodicLoop, TicksAtThePeriodAndAllocatesNothingInside) {
  CountingHandler h(200);
  PeriodicLoop loop(test_options(1000000), h);  // 1 kHz
  h.loop_ = &loop;
  const std::int64_t t0 = monotonic_now_ns();
  loop.start();
  loop.join();
  const double elapsed_s = static_cast<double>(monotonic_now_ns() - t0) * 1e-9;
  EXPECT_EQ(h.seen_, 200);
  EXPECT_GE(elapsed_s, 0.199);
  EXPECT_LT(elapsed_s, 2.0);
  EXPECT_EQ(h.allocations_at_last_tick_, h.allocations_at_first_tick_)
      << "the loop or the hand-off allocated between the first and the last tick";
  EXPECT_GT(h.out_.overflows(), 0U) << "the test meant to exercise the overflow path";
  EXPECT_EQ(loop.stats().ticks(), 200U);
}

TEST(PeriodicLoop, OverrunIsCountedAndSkipsAheadInsteadOfBursting) {
  // 20 ms periods, so that the machine's own scheduling jitter (tests share two cores with
  // compilers) stays well below half a period and only the deliberate stall overruns.
  CountingHandler h(20);
  h.stall_at_ = 5;
  h.stall_ns_ = 70000000;  // 3.5 periods
  PeriodicLoop loop(test_options(20000000), h);
  h.loop_ = &loop;
  loop.start();
  loop.join();
  EXPECT_GE(loop.stats().overruns(), 1U);
  // Work ended 3.5 periods after the tick's deadline, i.e. 2.5 after the next: deadlines +1, +2
  // and +3 are past, so three periods are skipped and the next tick is due at +4, not run at once.
  // (3 when the sleep is exact; a busy machine may oversleep into a fourth.) Either way the next
  // tick's deadline is the first one after the stall ended: skipped ahead, no burst.
  EXPECT_GE(h.skipped_after_stall_, 3U);
  EXPECT_GT(h.deadline_after_stall_, h.stall_end_ns_);
  EXPECT_LE(h.deadline_after_stall_ - h.stall_end_ns_, 20000000);
  EXPECT_GE(loop.stats().skipped_periods(), 3U);
}

TEST(PeriodicLoop, SaysOnceWhatItCouldNotObtain) {
  CountingHandler h(2);
  LoopOptions o = test_options(1000000);
  o.priority = 10;
  PeriodicLoop loop(o, h);
  h.loop_ = &loop;
  loop.start();
  loop.join();
  // Either SCHED_FIFO was granted (root, CAP_SYS_NICE) or there is exactly one message about it.
  if (!loop.setup().fifo) {
    ASSERT_EQ(loop.setup().messages.size(), 1U);
    EXPECT_NE(loop.setup().messages[0].find("SCHED_FIFO"), std::string::npos);
  } else {
    EXPECT_TRUE(loop.setup().messages.empty());
  }
}
