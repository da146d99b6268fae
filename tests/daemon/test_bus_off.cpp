// CAN bus-off while playing: the engine faults with cause bus_off at the tick the controller
// reports it, ramps the command out to hold (a ramp in the recorded command, never a step), then
// disables the nodes and latches FAULT.
//
// The in-process bus has no controller and so no error states of its own; here a Bus decorator
// reports bus-off from a chosen moment, which is what SocketCanBus does on receiving an error
// frame with CAN_ERR_BUSOFF (that path is tested on a real kernel's vcan0 in tests/vm/test_vcan.cpp,
// where the test injects the error frame through a raw socket). Frames keep flowing here, as on a
// controller that restarts itself (restart-ms); the fault must come from the state, not from
// answers going missing, so the lost-sample limit is set out of reach.

#include "engine_rig.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <numbers>

using namespace rigdrive;
using daemon::FaultCause;
using daemon::PlaybackState;
using daemon::RequestKind;

namespace {

class BusOffSwitch final : public can::Bus {
 public:
  explicit BusOffSwitch(std::unique_ptr<can::Bus> inner) : inner_(std::move(inner)) {}
  void set_bus_off(bool off) { off_.store(off); }
  can::IoResult send(const can::Frame& f, std::chrono::nanoseconds timeout) noexcept override { return inner_->send(f, timeout); }
  can::IoResult receive(can::Frame& f, std::chrono::nanoseconds timeout) noexcept override { return inner_->receive(f, timeout); }
  can::BusState state() const noexcept override { return off_.load() ? can::BusState::bus_off : inner_->state(); }
  can::BusStatistics statistics() const noexcept override {
    can::BusStatistics s = inner_->statistics();
    if (off_.load()) s.bus_off_events += 1;
    return s;
  }
  const std::string& name() const noexcept override { return inner_->name(); }

 private:
  std::unique_ptr<can::Bus> inner_;
  std::atomic<bool> off_{false};
};

// The trailer rig of engine_rig.hpp with the host's bus behind the switch.
struct BusOffRig {
  explicit BusOffRig(rig::RigConfig r)
      : rig(std::move(r)),
        host(bus.open(can::host_filters())),
        node_bus(bus.open(sim::RigNodes::filters())),
        nodes(std::make_unique<sim::TrailerAxle>(sim::TrailerParams{}), *node_bus, sim::NodeConfig{}),
        session(host, daemon::session_config(rig)),
        engine(rig, session, &records, nullptr, &faults),
        thread([this](std::stop_token s) { nodes.run(s); }) {}
  ~BusOffRig() {
    thread.request_stop();
    thread.join();
  }

  rig::RigConfig rig;
  can::InProcessBus bus{"inproc-busoff"};
  BusOffSwitch host;
  std::unique_ptr<can::Bus> node_bus;
  sim::RigNodes nodes;
  can::PlaybackSession session;
  rt::Handoff<daemon::TickRecord> records{8192};
  rt::Handoff<daemon::FaultEvent> faults{64};
  daemon::PlaybackEngine engine;
  std::jthread thread;
};

}  // namespace

TEST(BusOff, WhilePlayingFaultsAtOnceAndRampsOutToHold) {
  rig::RigConfig cfg = test::trailer_rig();
  cfg.max_consecutive_lost = 100000;  // only the bus state may raise this fault
  BusOffRig rig(cfg);
  const auto drive = test::smooth_drive(3.0);
  const daemon::LoadedDrive loaded = daemon::load_drive(drive, rig.rig);
  daemon::Recorder recorder(rig.rig, loaded.samples);
  ASSERT_TRUE(rig.engine.request({RequestKind::arm, &loaded}));
  rig.engine.tick();
  ASSERT_TRUE(rig.engine.request({RequestKind::start, nullptr}));
  const int trip_at = 300;  // well inside PLAYING (ramp in is 52 ticks)
  std::uint32_t trip_tick = 0;
  std::vector<PlaybackState> states;
  for (int t = 0; t < 5000 && !recorder.finished(); ++t) {
    if (t == trip_at) {
      trip_tick = rig.engine.status().tick.load() + 1;  // the next tick sees it
      rig.host.set_bus_off(true);
    }
    rig.engine.tick();
    states.push_back(rig.engine.state());
    daemon::TickRecord r;
    while (rig.records.pop(r)) recorder.add(r);
  }
  ASSERT_TRUE(recorder.finished());
  ASSERT_EQ(states[trip_at - 1], PlaybackState::playing);
  EXPECT_EQ(states[trip_at], PlaybackState::ramp_out) << "the tick that sees bus-off starts the ramp out";
  EXPECT_EQ(rig.engine.state(), PlaybackState::fault) << "latched after the ramp";

  std::vector<daemon::FaultEvent> faults;
  daemon::FaultEvent e;
  while (rig.faults.pop(e)) faults.push_back(e);
  ASSERT_FALSE(faults.empty());
  EXPECT_EQ(faults[0].cause, FaultCause::bus_off) << daemon::describe(faults[0]);
  EXPECT_EQ(faults[0].tick, trip_tick);
  EXPECT_EQ(faults[0].state, PlaybackState::playing);
  EXPECT_NE(daemon::describe(faults[0]).find("bus_off"), std::string::npos) << daemon::describe(faults[0]);

  // The recorded command: the drive up to the fault, then a ramp to hold no steeper than the
  // quarter-sine ramp of ramp_out_s allows, ending exactly at hold.
  const daemon::Recording rec = recorder.result();
  EXPECT_TRUE(rec.ended_in_fault);
  EXPECT_FALSE(rec.drive_completed);
  const int ramp_out = rig.rig.ramp_ticks(rig.rig.ramp_out_s);
  const Eigen::Index cmd = rec.full.find_channel("CMD_LEFT_Z");
  const Eigen::Index last = rec.full.samples() - 1;
  EXPECT_EQ(rec.full(last, cmd), 0.0);
  const Eigen::Index ramp_from = last - ramp_out;
  const double from = rec.full(ramp_from, cmd);
  ASSERT_GT(std::fabs(from), 1e-4) << "the fault came while the actuator was away from hold";
  for (Eigen::Index t = ramp_from + 1; t <= last; ++t) {
    EXPECT_LE(std::fabs(rec.full(t, cmd) - rec.full(t - 1, cmd)),
              std::numbers::pi * std::fabs(from) / (2.0 * ramp_out) + 1e-12) << "tick " << t;
  }
}

TEST(BusOff, WhileIdleIsNotAFaultButArmingOnItIs) {
  // Nothing is enabled in IDLE, so nothing to fault; the first ARMED tick sees the bus-off and
  // latches FAULT before any motion starts.
  rig::RigConfig cfg = test::trailer_rig();
  BusOffRig rig(cfg);
  rig.host.set_bus_off(true);
  for (int t = 0; t < 5; ++t) rig.engine.tick();
  EXPECT_EQ(rig.engine.state(), PlaybackState::idle);
  const auto drive = test::smooth_drive(1.0);
  const daemon::LoadedDrive loaded = daemon::load_drive(drive, rig.rig);
  ASSERT_TRUE(rig.engine.request({RequestKind::arm, &loaded}));
  for (int t = 0; t < 5; ++t) rig.engine.tick();
  EXPECT_EQ(rig.engine.state(), PlaybackState::fault);
  daemon::FaultEvent e;
  ASSERT_TRUE(rig.faults.pop(e));
  EXPECT_EQ(e.cause, FaultCause::bus_off) << daemon::describe(e);
}
