#pragma once
// Glue between the periodic RT loop and the playback engine: one engine tick per period, plus the
// evidence the watchdog needs (ticks keep coming), then the consumers of the tick's hand-offs are
// woken. RT-safe: on_tick calls engine.tick() and signals the wakeups.
//
// hold_for_test(true) makes the loop skip the engine (no request handled, no record): what the
// non-RT side sees of a stalled RT loop, for the tests of its answers on a stall.

#include "rigdrive/daemon/playback_engine.hpp"
#include "rigdrive/rt/periodic_loop.hpp"
#include "rigdrive/rt/wakeup.hpp"

#include <atomic>
#include <vector>

namespace rigdrive::daemon {

class RtDriver final : public rt::TickHandler {
 public:
  explicit RtDriver(PlaybackEngine& engine, std::vector<rt::Wakeup*> consumers = {})
      : engine_(engine), consumers_(std::move(consumers)) {}
  void on_tick(const rt::TickContext& /*tick*/) noexcept override {
    if (held_.load(std::memory_order_relaxed)) return;
    engine_.tick();
    for (rt::Wakeup* w : consumers_) w->signal();
  }
  void hold_for_test(bool held) noexcept { held_.store(held, std::memory_order_relaxed); }

 private:
  PlaybackEngine& engine_;
  std::vector<rt::Wakeup*> consumers_;
  std::atomic<bool> held_{false};
};

// Loop options from the rig configuration (period, priority, CPU).
rt::LoopOptions loop_options(const rig::RigConfig& rig, bool lock_memory);

}  // namespace rigdrive::daemon
