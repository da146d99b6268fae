// Response abort and warning levels on the engine, against the simulated trailer in lockstep (so
// the responses are the same in every run): a reference play without levels gives the responses;
// the tick, drive sample and value an abort or a warning must name are found by scanning them,
// independently of the engine's counters. An abort ramps out like every fault; a warning plays on;
// a lost answer neither counts nor ends a run (checked with answers dropped at random).

#include "engine_rig.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <optional>

using namespace rigdrive;
using daemon::FaultCause;
using daemon::PlaybackState;
using daemon::RequestKind;

namespace {

struct Played {
  daemon::Recording rec;
  std::vector<daemon::FaultEvent> faults;
  std::uint64_t warnings_counted = 0;
  PlaybackState state = PlaybackState::idle;
};

Played play(const rig::RigConfig& cfg, const signal::TimeHistory& drive) {
  test::EngineRig rig(cfg);
  const daemon::LoadedDrive loaded = daemon::load_drive(drive, rig.rig);
  daemon::Recorder recorder(rig.rig, loaded.samples);
  EXPECT_TRUE(rig.engine.request({RequestKind::arm, &loaded}));
  rig.engine.tick();
  EXPECT_TRUE(rig.engine.request({RequestKind::start, nullptr}));
  rig.run_until_recorded(recorder, 5000);
  EXPECT_TRUE(recorder.finished());
  // The scans below assume every answer arrived (a lost one neither counts nor ends a run).
  EXPECT_EQ(recorder.result().lost_ticks, 0) << "the simulator missed the lockstep window (machine overloaded?)";
  return {recorder.result(), rig.drain_faults(), rig.engine.status().response_warnings.load(), rig.engine.state()};
}

// Rows of the full record (one per enabled tick) at which a run of |response| > level reaches
// `count` samples: where a warning is marked, and the first one where an abort is raised.
std::vector<Eigen::Index> count_reached(const signal::TimeHistory& full, Eigen::Index channel, double level, int count) {
  std::vector<Eigen::Index> at;
  int run = 0;
  for (Eigen::Index t = 0; t < full.samples(); ++t) {
    run = std::fabs(full(t, channel)) > level ? run + 1 : 0;
    if (run == count) at.push_back(t);
  }
  return at;
}

double peak(const signal::TimeHistory& h, Eigen::Index channel) {
  return h.channel(channel).cwiseAbs().maxCoeff();
}

class ResponseLimits : public ::testing::Test {
 protected:
  void SetUp() override {
    reference_ = play(cfg_, drive_);
    ASSERT_TRUE(reference_.rec.drive_completed);
    ASSERT_TRUE(reference_.faults.empty());
    ASSERT_EQ(reference_.rec.warnings_total, 0);
    peak_ = peak(reference_.rec.window, 0);
    ASSERT_GT(peak_, 1.0) << "the drive must shake the spindle";
  }
  const rig::RigConfig cfg_ = test::trailer_rig();
  const signal::TimeHistory drive_ = test::smooth_drive(3.0);
  Played reference_;
  double peak_ = 0;
};

// Checks that `p` ended in a response_abort of channel 0 at full-record row `row` and ramped out.
void expect_abort_at(const Played& p, const Played& reference, const rig::RigConfig& cfg, Eigen::Index row) {
  ASSERT_FALSE(p.faults.empty());
  const daemon::FaultEvent& e = p.faults[0];
  EXPECT_EQ(e.cause, FaultCause::response_abort) << daemon::describe(e);
  EXPECT_EQ(e.channel, 1);
  EXPECT_EQ(e.state, PlaybackState::playing) << daemon::describe(e);
  EXPECT_EQ(e.tick, p.rec.first_tick + static_cast<std::uint32_t>(row)) << daemon::describe(e);
  EXPECT_EQ(e.drive_index, row - reference.rec.first_play_sample) << daemon::describe(e);
  EXPECT_EQ(e.value, reference.rec.full(row, 0)) << daemon::describe(e);
  EXPECT_EQ(e.limit, cfg.responses[0].abort_level);
  const std::string said = daemon::describe(e);
  EXPECT_NE(said.find("response_abort, channel 1"), std::string::npos) << said;
  EXPECT_NE(said.find("drive sample " + std::to_string(e.drive_index)), std::string::npos) << said;
  EXPECT_EQ(p.state, PlaybackState::fault);
  EXPECT_TRUE(p.rec.ended_in_fault);
  EXPECT_FALSE(p.rec.drive_completed);
  // The ramp out starts on the tick after the abort, from where the drive was, and ends at hold.
  const int ramp_out = cfg.ramp_ticks(cfg.ramp_out_s);
  EXPECT_EQ(p.rec.full.samples(), row + 1 + ramp_out);
  const Eigen::Index cmd = p.rec.full.find_channel("CMD_LEFT_Z");
  const double from = std::fabs(p.rec.full(row, cmd));
  for (Eigen::Index t = row + 1; t < p.rec.full.samples(); ++t) {
    EXPECT_LE(std::fabs(p.rec.full(t, cmd) - p.rec.full(t - 1, cmd)), std::numbers::pi * from / (2.0 * ramp_out) + 1e-12) << t;
  }
  EXPECT_EQ(p.rec.full(p.rec.full.samples() - 1, cmd), 0.0);
}

}  // namespace

TEST_F(ResponseLimits, AbortLevelExceededFaultsAndRampsOutNamingChannelSampleValue) {
  rig::RigConfig cfg = cfg_;
  cfg.responses[0].abort_level = 0.5 * peak_;
  const auto expected = count_reached(reference_.rec.full, 0, cfg.responses[0].abort_level, 1);
  ASSERT_FALSE(expected.empty());
  ASSERT_GT(expected[0], reference_.rec.first_play_sample) << "the test wants the abort while PLAYING";
  const Played p = play(cfg, drive_);
  expect_abort_at(p, reference_, cfg, expected[0]);
  EXPECT_EQ(p.faults.size(), 1U) << "one fault: later samples beyond the level are the same event";
}

TEST_F(ResponseLimits, AbortCountsConsecutiveSamples) {
  // The first excursion beyond the level is r samples long: abort_count r aborts at its last
  // sample, r + 1 rides it out and aborts at the first longer excursion (or never).
  const double level = 0.5 * peak_;
  const auto first = count_reached(reference_.rec.full, 0, level, 1);
  ASSERT_FALSE(first.empty());
  int r = 0;
  while (std::fabs(reference_.rec.full(first[0] + r, 0)) > level) ++r;
  ASSERT_GE(r, 2) << "an excursion of one sample cannot show the count";
  for (const int count : {r, r + 1}) {
    SCOPED_TRACE("abort_count " + std::to_string(count));
    rig::RigConfig cfg = cfg_;
    cfg.responses[0].abort_level = level;
    cfg.responses[0].abort_count = count;
    const auto expected = count_reached(reference_.rec.full, 0, level, count);
    const Played p = play(cfg, drive_);
    if (count == r) {
      ASSERT_FALSE(expected.empty());
      ASSERT_EQ(expected[0], first[0] + r - 1);
    }
    if (expected.empty()) {
      EXPECT_TRUE(p.faults.empty());
      EXPECT_TRUE(p.rec.drive_completed);
    } else {
      expect_abort_at(p, reference_, cfg, expected[0]);
    }
  }
  // A count no excursion reaches: the drive plays to its end.
  rig::RigConfig cfg = cfg_;
  cfg.responses[0].abort_level = level;
  cfg.responses[0].abort_count = static_cast<int>(reference_.rec.full.samples());
  const Played p = play(cfg, drive_);
  EXPECT_TRUE(p.faults.empty());
  EXPECT_TRUE(p.rec.drive_completed);
}

TEST_F(ResponseLimits, WarningLevelExceededWarnsOncePerExcursionAndPlaysToTheEnd) {
  rig::RigConfig cfg = cfg_;
  cfg.responses[0].warning_level = 0.4 * peak_;
  cfg.responses[0].warning_count = 3;
  const auto expected = count_reached(reference_.rec.full, 0, cfg.responses[0].warning_level, 3);
  ASSERT_GE(expected.size(), 2U) << "the drive's excursions must warn more than once";
  const Played p = play(cfg, drive_);
  EXPECT_TRUE(p.faults.empty());
  EXPECT_TRUE(p.rec.drive_completed);
  EXPECT_EQ(p.state, PlaybackState::idle);
  ASSERT_EQ(p.rec.warnings.size(), expected.size());
  EXPECT_EQ(p.rec.warnings_total, static_cast<long long>(expected.size()));
  EXPECT_EQ(p.warnings_counted, expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) {
    const daemon::ResponseWarning& w = p.rec.warnings[i];
    EXPECT_EQ(w.channel, 0);
    EXPECT_EQ(w.tick, p.rec.first_tick + static_cast<std::uint32_t>(expected[i])) << i;
    const Eigen::Index in_drive = expected[i] - reference_.rec.first_play_sample;
    EXPECT_EQ(w.drive_index, in_drive >= 0 && in_drive < drive_.samples() ? in_drive : -1) << i;
    EXPECT_EQ(w.value, reference_.rec.full(expected[i], 0)) << i;
  }
  EXPECT_EQ(reference_.rec.full.samples(), p.rec.full.samples()) << "a warning changes nothing of the play";
}

TEST_F(ResponseLimits, WarningsBeforeAnAbortAreKept) {
  rig::RigConfig cfg = cfg_;
  cfg.responses[1].warning_level = 0.2 * peak(reference_.rec.window, 1);
  cfg.responses[0].abort_level = 0.7 * peak_;
  const auto abort_at = count_reached(reference_.rec.full, 0, cfg.responses[0].abort_level, 1);
  ASSERT_FALSE(abort_at.empty());
  std::vector<Eigen::Index> warned;
  for (Eigen::Index t : count_reached(reference_.rec.full, 1, cfg.responses[1].warning_level, 1)) {
    if (t <= abort_at[0]) warned.push_back(t);
  }
  ASSERT_FALSE(warned.empty());
  const Played p = play(cfg, drive_);
  expect_abort_at(p, reference_, cfg, abort_at[0]);
  ASSERT_GE(p.rec.warnings.size(), warned.size());
  for (std::size_t i = 0; i < warned.size(); ++i) {
    EXPECT_EQ(p.rec.warnings[i].channel, 1);
    EXPECT_EQ(p.rec.warnings[i].tick, p.rec.first_tick + static_cast<std::uint32_t>(warned[i]));
  }
}

TEST(ResponseLimitsWithLosses, ALostSampleNeitherCountsNorEndsARun) {
  // Answers dropped at random (reproducibly): the warnings each tick marks must follow the count
  // over the samples that arrived, read from the tick records themselves (which answers came).
  rig::RigConfig cfg = test::trailer_rig();
  cfg.lockstep_timeout_s = 0.01;     // a dropped answer costs one short wait
  cfg.max_consecutive_lost = 1000;   // losses are the point here, not a fault
  cfg.responses[0].warning_level = 0.5;
  cfg.responses[0].warning_count = 4;
  sim::NodeConfig nodes;
  nodes.faults.drop_probability = 0.1;
  nodes.faults.seed = 7;
  test::EngineRig rig(cfg, nodes);
  const auto drive = test::smooth_drive(3.0);
  const daemon::LoadedDrive loaded = daemon::load_drive(drive, rig.rig);
  ASSERT_TRUE(rig.engine.request({RequestKind::arm, &loaded}));
  ASSERT_TRUE(rig.engine.request({RequestKind::start, nullptr}));
  int run = 0;
  int warned = 0, lost = 0, lost_within_runs = 0;
  bool started = false;
  for (int t = 0; t < 5000; ++t) {
    rig.engine.tick();
    daemon::TickRecord r;
    bool back_at_rest = false;
    while (rig.records.pop(r)) {
      if (!daemon::rules(r.state).nodes_enabled) {
        back_at_rest = started;
        continue;
      }
      started = true;
      bool expect_warning = false;
      if ((r.response_received & 1U) != 0) {
        run = std::fabs(r.response[0]) > cfg.responses[0].warning_level ? run + 1 : 0;
        expect_warning = run == cfg.responses[0].warning_count;
      } else {
        ++lost;
        if (run > 0) ++lost_within_runs;
      }
      ASSERT_EQ((r.response_warning & 1U) != 0, expect_warning) << "tick " << r.tick << ", run " << run;
      EXPECT_EQ(r.response_warning & 2U, 0U) << "channel 2 has no level";
      if (expect_warning) ++warned;
    }
    if (back_at_rest) break;
  }
  EXPECT_EQ(rig.engine.state(), PlaybackState::idle);
  EXPECT_TRUE(rig.drain_faults().empty());
  EXPECT_GT(warned, 1);
  EXPECT_GT(lost_within_runs, 0) << "no answer was lost inside a run: the test shows nothing (" << lost << " lost)";
  EXPECT_EQ(rig.engine.status().response_warnings.load(), static_cast<std::uint64_t>(warned));
}
