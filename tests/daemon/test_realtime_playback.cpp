// Realtime pacing on the in-process bus, natively: the RT loop (rt::PeriodicLoop) drives the
// engine at 204.8 Hz against the simulated trailer. Asserted: zero overruns, zero lost ticks, and
// no allocation on the RT thread between the first and the last tick (a counting operator new,
// per thread, in this test binary).

#include "engine_rig.hpp"

#include "rigdrive/daemon/rt_driver.hpp"

#include <gtest/gtest.h>

#include <pthread.h>
#include <sched.h>

#include <cstdlib>
#include <new>

namespace {
thread_local std::uint64_t thread_allocations = 0;
}  // namespace

void* operator new(std::size_t size) {
  ++thread_allocations;
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) { return operator new(size); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

using namespace rigdrive;

namespace {

// Counts the RT thread's allocations from its first tick to its last.
class CountingDriver final : public rt::TickHandler {
 public:
  explicit CountingDriver(daemon::PlaybackEngine& e) : engine_(e) {}
  void on_tick(const rt::TickContext& tick) noexcept override {
    if (!started_) {
      started_ = true;
      at_first_ = thread_allocations;
    }
    skipped_ += tick.skipped;
    engine_.tick();
    at_last_ = thread_allocations;
  }
  daemon::PlaybackEngine& engine_;
  bool started_ = false;
  std::uint64_t at_first_ = 0;
  std::uint64_t at_last_ = 0;
  std::uint64_t skipped_ = 0;
};

}  // namespace

TEST(RealtimePlayback, ZeroOverrunsZeroLossesNoAllocationAt204Hz) {
  test::EngineRig rig(test::trailer_rig(daemon::Pacing::realtime));
  const auto drive = test::smooth_drive(2.0);
  const daemon::LoadedDrive loaded = daemon::load_drive(drive, rig.rig);
  daemon::Recorder recorder(rig.rig, loaded.samples);
  CountingDriver driver(rig.engine);
  // The guarantee is a real-time one: the loop at SCHED_FIFO 80 and the simulated nodes just
  // below it, so the machine's other work (compilers on the same two cores) cannot delay them.
  rt::LoopOptions o = daemon::loop_options(rig.rig, /*lock_memory=*/false);
  rt::PeriodicLoop loop(o, driver);
  loop.start();
  if (!loop.setup().fifo) {
    loop.request_stop();
    loop.join();
    GTEST_SKIP() << "zero overruns are a SCHED_FIFO guarantee and SCHED_FIFO is not permitted here: "
                 << loop.setup().messages.front();
  }
  sched_param nodes_param{};
  nodes_param.sched_priority = o.priority - 1;
  ASSERT_EQ(pthread_setschedparam(rig.thread.native_handle(), SCHED_FIFO, &nodes_param), 0);
  ASSERT_TRUE(rig.engine.request({daemon::RequestKind::arm, &loaded}));
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  ASSERT_TRUE(rig.engine.request({daemon::RequestKind::start, nullptr}));
  // The recorder consumes on this (non-RT) thread, as the daemon's recorder thread does.
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (!recorder.finished() && std::chrono::steady_clock::now() < give_up) {
    daemon::TickRecord r;
    while (rig.records.pop(r)) recorder.add(r);
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  loop.request_stop();
  loop.join();
  ASSERT_TRUE(recorder.finished());
  const daemon::Recording rec = recorder.result();
  EXPECT_EQ(rec.window.samples(), drive.samples());
  EXPECT_TRUE(rec.drive_completed);
  EXPECT_EQ(rec.lost_ticks, 0);
  EXPECT_EQ(loop.stats().overruns(), 0U);
  EXPECT_EQ(driver.skipped_, 0U);
  EXPECT_EQ(rig.engine.status().lost_ticks.load(), 0U);
  EXPECT_EQ(rig.records.overflows(), 0U);
  EXPECT_EQ(driver.at_last_, driver.at_first_) << "the RT thread allocated while ticking";
  const auto s = loop.stats().summary();
  RecordProperty("latency_p99_us", std::to_string(s.latency_p99_us));
  std::printf("wake-up latency p50 %.0f us, p99 %.0f us, max %.0f us over %llu ticks\n", s.latency_p50_us,
              s.latency_p99_us, s.latency_max_us, static_cast<unsigned long long>(s.ticks));
}
