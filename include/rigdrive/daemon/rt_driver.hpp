#pragma once
// Glue between the periodic RT loop and the playback engine: one engine tick per period, plus the
// evidence the watchdog needs (ticks keep coming). RT-safe: on_tick only calls engine.tick().

#include "rigdrive/daemon/playback_engine.hpp"
#include "rigdrive/rt/periodic_loop.hpp"

#include <atomic>
#include <cstdint>

namespace rigdrive::daemon {

class RtDriver final : public rt::TickHandler {
 public:
  explicit RtDriver(PlaybackEngine& engine) : engine_(engine) {}
  void on_tick(const rt::TickContext& tick) noexcept override {
    if (tick.skipped > 0) skipped_.store(skipped_.load(std::memory_order_relaxed) + tick.skipped, std::memory_order_relaxed);
    engine_.tick();
  }
  // Periods skipped after overruns: each is a tick the rig did not get on time.
  std::uint64_t skipped() const noexcept { return skipped_.load(std::memory_order_relaxed); }

 private:
  PlaybackEngine& engine_;
  std::atomic<std::uint64_t> skipped_{0};
};

// Loop options from the rig configuration (period, priority, CPU).
rt::LoopOptions loop_options(const RigConfig& rig, bool lock_memory);

}  // namespace rigdrive::daemon
