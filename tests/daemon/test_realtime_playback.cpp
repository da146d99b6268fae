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

#include "allocation_counter.hpp"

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

struct LoopRun {
  bool fifo = false;
  std::string why_not_fifo;
  daemon::Recording rec;
  bool finished = false;
  std::uint64_t overruns = 0, skipped = 0, lost_ticks = 0, overflows = 0, allocations = 0;
  rt::TimingSummary timing;
};

// Plays a 2 s drive through the RT loop at 204.8 Hz: the loop at SCHED_FIFO 80 and the simulated
// nodes just below it, so other work on the machine cannot delay them (when permitted).
LoopRun run_on_rt_loop(rig::Pacing pacing) {
  LoopRun out;
  test::EngineRig rig(test::trailer_rig(pacing));
  const auto drive = test::smooth_drive(2.0);
  const daemon::LoadedDrive loaded = daemon::load_drive(drive, rig.rig);
  daemon::Recorder recorder(rig.rig, loaded.samples);
  CountingDriver driver(rig.engine);
  rt::LoopOptions o = daemon::loop_options(rig.rig, /*lock_memory=*/false);
  rt::PeriodicLoop loop(o, driver);
  loop.start();
  out.fifo = loop.setup().fifo;
  if (!out.fifo) {
    out.why_not_fifo = loop.setup().messages.front();
  } else {
    sched_param nodes_param{};
    nodes_param.sched_priority = o.priority - 1;
    pthread_setschedparam(rig.thread.native_handle(), SCHED_FIFO, &nodes_param);
  }
  rig.engine.request({daemon::RequestKind::arm, &loaded});
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  rig.engine.request({daemon::RequestKind::start, nullptr});
  // The recorder consumes on this (non-RT) thread, as the daemon's recorder thread does.
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (!recorder.finished() && std::chrono::steady_clock::now() < give_up) {
    daemon::TickRecord r;
    while (rig.records.pop(r)) recorder.add(r);
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  loop.request_stop();
  loop.join();
  out.finished = recorder.finished();
  out.rec = recorder.result();
  out.overruns = loop.stats().overruns();
  out.skipped = driver.skipped_;
  out.lost_ticks = rig.engine.status().lost_ticks.load();
  out.overflows = rig.records.overflows();
  out.allocations = driver.at_last_ - driver.at_first_;
  out.timing = loop.stats().summary();
  std::printf("wake-up latency p50 %.0f us, p99 %.0f us, max %.0f us over %llu ticks, %llu overruns%s\n",
              out.timing.latency_p50_us, out.timing.latency_p99_us, out.timing.latency_max_us,
              static_cast<unsigned long long>(out.timing.ticks), static_cast<unsigned long long>(out.overruns),
              out.fifo ? " (SCHED_FIFO)" : " (normal priority)");
  return out;
}

}  // namespace

// Unit: the engine on the real RT loop (lockstep, so the result does not depend on how busy the
// machine is): complete, nothing dropped, and no allocation on the RT thread.
TEST(RealtimePlayback, RtLoopPlaysTheDriveWithoutAllocating) {
  const LoopRun r = run_on_rt_loop(rig::Pacing::lockstep);
  ASSERT_TRUE(r.finished);
  EXPECT_TRUE(r.rec.drive_completed);
  EXPECT_EQ(r.rec.window.samples(), test::smooth_drive(2.0).samples());
  EXPECT_EQ(r.rec.lost_ticks, 0);
  EXPECT_EQ(r.overflows, 0U);
  EXPECT_EQ(r.allocations, 0U) << "the RT thread allocated while ticking";
}

// The real-time guarantee, realtime pacing: zero overruns and zero lost samples at 204.8 Hz.
// Disabled in the unit run (a shared CI machine with a CPU quota throttles even SCHED_FIFO
// threads); ctest runs it under the label "rt" (tests/daemon/tests.cmake).
TEST(RealtimePlayback, DISABLED_ZeroOverrunsZeroLossesAt204Hz) {
  const LoopRun r = run_on_rt_loop(rig::Pacing::realtime);
  ASSERT_TRUE(r.fifo) << "zero overruns are a SCHED_FIFO guarantee: " << r.why_not_fifo;
  ASSERT_TRUE(r.finished);
  EXPECT_TRUE(r.rec.drive_completed);
  EXPECT_EQ(r.rec.lost_ticks, 0);
  EXPECT_EQ(r.lost_ticks, 0U);
  EXPECT_EQ(r.overruns, 0U);
  EXPECT_EQ(r.skipped, 0U);
  EXPECT_EQ(r.allocations, 0U);
}
