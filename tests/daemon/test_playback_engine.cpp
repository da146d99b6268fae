// The engine end to end against the simulated trailer rig on the in-process bus (lockstep pacing,
// so every assertion is exact): arm, ramp in, play, ramp out, nothing lost; the recorded response
// equals the plant run offline on the recorded command; each fault ramps out with cause and tick.

#include "engine_rig.hpp"

#include "rigdrive/sim/plant.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

using namespace rigdrive;
using daemon::FaultCause;
using daemon::PlaybackState;
using daemon::Request;
using daemon::RequestKind;

namespace {

void arm_and_start(test::EngineRig& rig, const daemon::LoadedDrive& drive) {
  ASSERT_TRUE(rig.engine.request({RequestKind::arm, &drive}));
  rig.engine.tick();
  ASSERT_EQ(rig.engine.state(), PlaybackState::armed);
  ASSERT_TRUE(rig.engine.request({RequestKind::start, nullptr}));
}

// Largest change of a command channel from one tick to the next.
double max_step(const signal::TimeHistory& h, Eigen::Index c, Eigen::Index from = 0) {
  double m = 0;
  for (Eigen::Index t = from + 1; t < h.samples(); ++t) m = std::max(m, std::fabs(h(t, c) - h(t - 1, c)));
  return m;
}

}  // namespace

TEST(PlaybackEngine, PlaysADriveEndToEndNothingLost) {
  test::EngineRig rig;
  const auto drive = test::smooth_drive(3.0);
  ASSERT_FALSE(rig::check_drive(drive, rig.rig).has_value());
  const daemon::LoadedDrive loaded = daemon::load_drive(drive, rig.rig);
  daemon::Recorder recorder(rig.rig, loaded.samples);
  rig.engine.tick();  // one idle tick first: the recorder must ignore it
  daemon::TickRecord r;
  while (rig.records.pop(r)) recorder.add(r);
  arm_and_start(rig, loaded);
  rig.run_until_recorded(recorder, 5000);
  ASSERT_TRUE(recorder.finished());
  EXPECT_EQ(rig.engine.state(), PlaybackState::idle);
  const daemon::Recording rec = recorder.result();
  const int ramp_in = rig.rig.ramp_ticks(rig.rig.ramp_in_s);
  const int ramp_out = rig.rig.ramp_ticks(rig.rig.ramp_out_s);
  EXPECT_EQ(rec.window.samples(), drive.samples());
  EXPECT_EQ(rec.full.samples(), 1 + ramp_in + drive.samples() + ramp_out);  // ARMED tick, ramps, drive
  EXPECT_EQ(rec.first_play_sample, 1 + ramp_in);
  EXPECT_EQ(rec.lost_ticks, 0);
  EXPECT_TRUE(rec.drive_completed);
  EXPECT_FALSE(rec.ended_in_fault);
  EXPECT_TRUE(rig.drain_faults().empty());
  EXPECT_EQ(rig.records.overflows(), 0U);
  // The window's commands are the drive, sample for sample.
  const Eigen::Index cmd0 = rec.window.find_channel("CMD_LEFT_Z");
  const Eigen::Index cmd1 = rec.window.find_channel("CMD_RIGHT_Z");
  ASSERT_GE(cmd0, 0);
  for (Eigen::Index k = 0; k < drive.samples(); ++k) {
    ASSERT_EQ(rec.window(k, cmd0), drive(k, 0)) << k;
    ASSERT_EQ(rec.window(k, cmd1), drive(k, 1)) << k;
  }
  // Independent check: the same plant run offline on the recorded command (quantized to counts as
  // the nodes see it) gives the recorded responses, to the float32 of RESPONSE frames.
  signal::TimeHistory cmd({{"L", "m"}, {"R", "m"}}, 204.8, rec.full.samples());
  for (Eigen::Index t = 0; t < cmd.samples(); ++t) {
    cmd(t, 0) = std::round(rec.full(t, cmd0) / 1e-6) * 1e-6;
    cmd(t, 1) = std::round(rec.full(t, cmd1) / 1e-6) * 1e-6;
  }
  sim::TrailerAxle offline{sim::TrailerParams{}};
  const auto expected = sim::simulate(offline, cmd);
  for (Eigen::Index t = 0; t < cmd.samples(); ++t) {
    for (int j = 0; j < 2; ++j) {
      ASSERT_EQ(rec.full(t, j), static_cast<double>(static_cast<float>(expected(t, j)))) << "tick " << t << " ch " << j;
    }
  }
  // Ramps are ramps: never more per tick than the raised cosine's peak slope.
  const double d_in = std::fabs(drive(0, 0));
  EXPECT_LE(max_step(rec.full.segment(0, 1 + ramp_in), cmd0), std::numbers::pi * d_in / (2.0 * ramp_in) + 1e-12);
  EXPECT_EQ(rec.full(rec.full.samples() - 1, cmd0), 0.0) << "the ramp out ends at hold";
}

TEST(PlaybackEngine, SilentNodeIsLostSamplesFaultAndRampsOut) {
  sim::NodeConfig nodes;
  nodes.faults.silent_from_tick = 300;
  nodes.faults.silent_node = 2;
  rig::RigConfig cfg = test::trailer_rig();
  cfg.lockstep_timeout_s = 0.02;
  test::EngineRig rig(cfg, nodes);
  const auto drive = test::smooth_drive(3.0);
  const daemon::LoadedDrive loaded = daemon::load_drive(drive, rig.rig);
  daemon::Recorder recorder(rig.rig, loaded.samples);
  arm_and_start(rig, loaded);
  rig.run_until_recorded(recorder, 5000);
  ASSERT_TRUE(recorder.finished());
  EXPECT_EQ(rig.engine.state(), PlaybackState::fault);
  const auto faults = rig.drain_faults();
  ASSERT_FALSE(faults.empty());
  EXPECT_EQ(faults[0].cause, FaultCause::lost_samples);
  EXPECT_EQ(faults[0].node, 2);
  // Ticks 300, 301, 302 lost: the third in a row is the fault.
  EXPECT_EQ(faults[0].tick, 302U) << daemon::describe(faults[0]);
  const daemon::Recording rec = recorder.result();
  EXPECT_TRUE(rec.ended_in_fault);
  EXPECT_FALSE(rec.drive_completed);
  const int ramp_out = rig.rig.ramp_ticks(rig.rig.ramp_out_s);
  EXPECT_EQ(rec.full.samples(), 303 + ramp_out) << "ramp out starts on the tick after the fault";
  // The ramp from wherever the drive was: no step, and it ends at hold.
  const Eigen::Index cmd0 = rec.full.find_channel("CMD_LEFT_Z");
  const double from = rec.full(302, cmd0);
  EXPECT_LE(max_step(rec.full.segment(302, ramp_out + 1), cmd0), std::numbers::pi * std::fabs(from) / (2.0 * ramp_out) + 1e-12);
  EXPECT_EQ(rec.full(rec.full.samples() - 1, cmd0), 0.0);
  EXPECT_GE(rec.lost_ticks, 3);
  // Latched: a new drive is refused until reset.
  EXPECT_TRUE(rig.engine.request({RequestKind::arm, &loaded}));
  rig.engine.tick();
  EXPECT_EQ(rig.engine.state(), PlaybackState::fault);
  EXPECT_EQ(rig.engine.status().refused_requests.load(), 1U);
  EXPECT_TRUE(rig.engine.request({RequestKind::reset, nullptr}));
  rig.engine.tick();
  EXPECT_EQ(rig.engine.state(), PlaybackState::idle);
}

TEST(PlaybackEngine, EmcyFromTheNodesIsAFault) {
  // Without the host heartbeat the nodes perform their fault reaction and send EMCY.
  test::EngineRig rig;
  const auto drive = test::smooth_drive(3.0);
  const daemon::LoadedDrive loaded = daemon::load_drive(drive, rig.rig);
  daemon::Recorder recorder(rig.rig, loaded.samples);
  arm_and_start(rig, loaded);
  rig.session.set_host_heartbeat(false);
  // Lockstep runs faster than real time; give the nodes' 300 ms watch real time to expire.
  rig.run_until_recorded(recorder, 5000, [](int) { std::this_thread::sleep_for(std::chrono::milliseconds(1)); });
  ASSERT_TRUE(recorder.finished());
  const auto faults = rig.drain_faults();
  ASSERT_FALSE(faults.empty());
  EXPECT_EQ(faults[0].cause, FaultCause::emcy) << daemon::describe(faults[0]);
  EXPECT_EQ(rig.engine.state(), PlaybackState::fault);
}

TEST(PlaybackEngine, FeedbackOutsideTheStrokeIsAFault) {
  rig::RigConfig cfg = test::trailer_rig();
  cfg.actuators[0].stroke_max_m = 0.005;  // the drive goes to ~1 cm: feedback crosses 5 mm
  cfg.actuators[0].stroke_min_m = -0.08;
  test::EngineRig rig(cfg);
  const auto drive = test::smooth_drive(3.0);
  ASSERT_TRUE(rig::check_drive(drive, rig.rig).has_value()) << "check_drive would refuse it";
  const daemon::LoadedDrive loaded = daemon::load_drive(drive, rig.rig);  // played anyway: the RT check must catch it
  daemon::Recorder recorder(rig.rig, loaded.samples);
  arm_and_start(rig, loaded);
  rig.run_until_recorded(recorder, 5000);
  const auto faults = rig.drain_faults();
  ASSERT_FALSE(faults.empty());
  EXPECT_EQ(faults[0].cause, FaultCause::feedback_stroke);
  EXPECT_EQ(faults[0].node, 1);
  EXPECT_GT(faults[0].value, 0.005);
  EXPECT_EQ(faults[0].limit, 0.005);
  const daemon::Recording rec = recorder.result();
  EXPECT_TRUE(rec.ended_in_fault);
  EXPECT_EQ(rec.full(rec.full.samples() - 1, rec.full.find_channel("CMD_LEFT_Z")), 0.0);
}

TEST(PlaybackEngine, StopWhilePlayingRampsOutToIdle) {
  test::EngineRig rig;
  const auto drive = test::smooth_drive(3.0);
  const daemon::LoadedDrive loaded = daemon::load_drive(drive, rig.rig);
  daemon::Recorder recorder(rig.rig, loaded.samples);
  arm_and_start(rig, loaded);
  rig.run_until_recorded(recorder, 5000, [&](int t) {
    if (t == 200) {
      EXPECT_TRUE(rig.engine.request({RequestKind::stop, nullptr}));
    }
  });
  ASSERT_TRUE(recorder.finished());
  EXPECT_EQ(rig.engine.state(), PlaybackState::idle);
  const daemon::Recording rec = recorder.result();
  EXPECT_FALSE(rec.ended_in_fault);
  EXPECT_FALSE(rec.drive_completed);
  EXPECT_GT(rec.missing_drive_samples, 0);
  EXPECT_TRUE(rig.drain_faults().empty());
  const Eigen::Index cmd0 = rec.full.find_channel("CMD_LEFT_Z");
  EXPECT_EQ(rec.full(rec.full.samples() - 1, cmd0), 0.0);
  // Nowhere a step: the largest tick-to-tick change of the whole record stays below the drive's
  // own largest change plus the ramp's peak slope.
  EXPECT_LT(max_step(rec.full, cmd0), 0.002);
}

TEST(PlaybackEngine, EstopIsImmediateWithTheEstopFlag) {
  test::EngineRig rig;
  const auto drive = test::smooth_drive(3.0);
  const daemon::LoadedDrive loaded = daemon::load_drive(drive, rig.rig);
  arm_and_start(rig, loaded);
  for (int t = 0; t < 100; ++t) rig.engine.tick();
  ASSERT_EQ(rig.engine.state(), PlaybackState::playing);
  ASSERT_TRUE(rig.engine.request({RequestKind::estop, nullptr}));
  rig.engine.tick();
  EXPECT_EQ(rig.engine.state(), PlaybackState::fault);
  daemon::TickRecord r, last;
  while (rig.records.pop(r)) last = r;
  EXPECT_EQ(last.command_flags, can::command_flags::estop) << "the tick after ESTOP carries the ESTOP flag, no ramp";
  const auto faults = rig.drain_faults();
  ASSERT_EQ(faults.size(), 1U);
  EXPECT_EQ(faults[0].cause, FaultCause::estop);
  EXPECT_EQ(faults[0].state, PlaybackState::playing);
}

// A script that resets and re-arms the moment an e-stop latched must not arm into the e-stop's
// own frames: the reset waits for them, takes a tick of its own (a disabled COMMAND, which
// acknowledges the nodes' fault), and only then may the arm come.
TEST(PlaybackEngine, AResetRightAfterAnEstopWaitsForItsFramesAndArmsCleanly) {
  test::EngineRig rig;
  const auto drive = test::smooth_drive(3.0);
  const daemon::LoadedDrive loaded = daemon::load_drive(drive, rig.rig);
  arm_and_start(rig, loaded);
  for (int t = 0; t < 100; ++t) rig.engine.tick();
  ASSERT_TRUE(rig.engine.request({RequestKind::estop, nullptr}));
  rig.engine.tick();
  ASSERT_EQ(rig.engine.state(), PlaybackState::fault);
  ASSERT_TRUE(rig.engine.request({RequestKind::reset, nullptr}));
  ASSERT_TRUE(rig.engine.request({RequestKind::arm, &loaded}));
  daemon::TickRecord r;
  while (rig.records.pop(r)) {
  }
  std::vector<daemon::TickRecord> after;
  for (int t = 0; t < 20; ++t) {
    rig.engine.tick();
    while (rig.records.pop(r)) after.push_back(r);
  }
  EXPECT_EQ(rig.engine.state(), PlaybackState::idle) << "the reset applied once the ESTOP frames were out, "
                                                        "and the arm queued with it was refused: it met FAULT";
  ASSERT_TRUE(rig.engine.request({RequestKind::arm, &loaded}));
  for (int t = 0; t < 20; ++t) {
    rig.engine.tick();
    while (rig.records.pop(r)) after.push_back(r);
  }
  const auto faults = rig.drain_faults();
  ASSERT_EQ(faults.size(), 1U) << (faults.empty() ? std::string("no fault") : daemon::describe(faults.back()));
  EXPECT_EQ(faults[0].cause, FaultCause::estop);
  EXPECT_EQ(rig.engine.state(), PlaybackState::armed);
  int estop_frames = 0;
  int disabled_idle = 0;
  for (const daemon::TickRecord& k : after) {
    if (k.command_flags == can::command_flags::estop) ++estop_frames;
    if (k.state == PlaybackState::idle && k.command_flags == 0) ++disabled_idle;
    if (k.state == PlaybackState::armed) {
      EXPECT_EQ(k.command_flags & can::command_flags::estop, 0) << "tick " << k.tick;
    }
  }
  EXPECT_EQ(estop_frames, 2) << "the e-stop's three ESTOP ticks all went out (one before the reset came)";
  EXPECT_GE(disabled_idle, 1);
}

TEST(PlaybackEngine, NodeHeartbeatLostIsAFault) {
  // A node that goes silent also stops its heartbeat. With the lost-sample limit set out of
  // reach, the heartbeat watch (300 ms) is what catches it.
  sim::NodeConfig nodes;
  nodes.faults.silent_from_tick = 150;
  nodes.faults.silent_node = 1;
  rig::RigConfig cfg = test::trailer_rig();
  cfg.max_consecutive_lost = 100000;
  cfg.lockstep_timeout_s = 0.005;
  test::EngineRig rig(cfg, nodes);
  const auto drive = test::smooth_drive(3.0);
  const daemon::LoadedDrive loaded = daemon::load_drive(drive, rig.rig);
  daemon::Recorder recorder(rig.rig, loaded.samples);
  arm_and_start(rig, loaded);
  rig.run_until_recorded(recorder, 5000);
  ASSERT_TRUE(recorder.finished());
  const auto faults = rig.drain_faults();
  ASSERT_FALSE(faults.empty());
  EXPECT_EQ(faults[0].cause, FaultCause::heartbeat_lost) << daemon::describe(faults[0]);
  EXPECT_EQ(faults[0].node, 1);
  EXPECT_GT(faults[0].tick, 150U);
  EXPECT_EQ(rig.engine.state(), PlaybackState::fault);
  const daemon::Recording rec = recorder.result();
  EXPECT_EQ(rec.full(rec.full.samples() - 1, rec.full.find_channel("CMD_LEFT_Z")), 0.0) << "ramped out to hold";
}
