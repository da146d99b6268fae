// Every (state, event) pair of the playback state machine, against the table written out again
// here by hand from issue 6 (so a change to the header's table shows up as a failing pair).
#include "rigdrive/daemon/state.hpp"

#include <gtest/gtest.h>

#include <map>
#include <utility>

using rigdrive::daemon::PlaybackEvent;
using rigdrive::daemon::PlaybackState;
using rigdrive::daemon::PlaybackStateMachine;
using S = PlaybackState;
using E = PlaybackEvent;

namespace {

const std::map<std::pair<S, E>, S>& expected_allowed() {
  static const std::map<std::pair<S, E>, S> table{
      {{S::idle, E::arm}, S::armed},          {{S::idle, E::estop}, S::fault},
      {{S::armed, E::start}, S::ramp_in},     {{S::armed, E::disarm}, S::idle},
      {{S::armed, E::stop}, S::idle},         {{S::armed, E::fault}, S::fault},
      {{S::armed, E::estop}, S::fault},       {{S::ramp_in, E::ramp_done}, S::playing},
      {{S::ramp_in, E::stop}, S::ramp_out},   {{S::ramp_in, E::fault}, S::ramp_out},
      {{S::ramp_in, E::estop}, S::fault},     {{S::playing, E::drive_end}, S::ramp_out},
      {{S::playing, E::stop}, S::ramp_out},   {{S::playing, E::fault}, S::ramp_out},
      {{S::playing, E::estop}, S::fault},     {{S::ramp_out, E::ramp_done}, S::idle},
      {{S::ramp_out, E::fault}, S::ramp_out}, {{S::ramp_out, E::estop}, S::fault},
      {{S::fault, E::reset}, S::idle},        {{S::fault, E::estop}, S::fault},
  };
  return table;
}

// Drives a fresh machine into `target` through allowed events only.
PlaybackStateMachine machine_in(S target) {
  PlaybackStateMachine m;
  auto step = [&m](E e) { EXPECT_TRUE(m.apply(e)); };
  switch (target) {
    case S::idle: break;
    case S::armed: step(E::arm); break;
    case S::ramp_in: step(E::arm); step(E::start); break;
    case S::playing: step(E::arm); step(E::start); step(E::ramp_done); break;
    case S::ramp_out: step(E::arm); step(E::start); step(E::ramp_done); step(E::stop); break;
    case S::fault: step(E::estop); break;
  }
  EXPECT_EQ(m.state(), target);
  return m;
}

}  // namespace

TEST(PlaybackState, EveryPairIsAllowedOrRefusedAsSpecified) {
  int allowed = 0;
  for (int s = 0; s < rigdrive::daemon::playback_state_count; ++s) {
    for (int e = 0; e < rigdrive::daemon::playback_event_count; ++e) {
      const S from = static_cast<S>(s);
      const E event = static_cast<E>(e);
      PlaybackStateMachine m = machine_in(from);
      const auto it = expected_allowed().find({from, event});
      const bool ok = m.apply(event);
      SCOPED_TRACE(std::string(to_string(from)) + " + " + std::string(to_string(event)));
      if (it == expected_allowed().end()) {
        EXPECT_FALSE(ok);
        EXPECT_EQ(m.state(), from) << "a refused event must not change the state";
      } else {
        ++allowed;
        EXPECT_TRUE(ok);
        EXPECT_EQ(m.state(), it->second);
      }
    }
  }
  EXPECT_EQ(allowed, 20);
}

TEST(PlaybackState, FaultWhilePlayingRampsOutThenLatchesUntilReset) {
  PlaybackStateMachine m = machine_in(S::playing);
  ASSERT_TRUE(m.apply(E::fault));
  EXPECT_EQ(m.state(), S::ramp_out) << "a fault while moving ramps out first";
  EXPECT_TRUE(m.current().nodes_enabled);
  EXPECT_TRUE(m.fault_latched());
  ASSERT_TRUE(m.apply(E::ramp_done));
  EXPECT_EQ(m.state(), S::fault) << "the end of a fault's ramp is FAULT, not IDLE";
  EXPECT_FALSE(m.current().nodes_enabled);
  EXPECT_FALSE(m.apply(E::arm)) << "FAULT is latched: no new drive before reset";
  EXPECT_FALSE(m.apply(E::start));
  ASSERT_TRUE(m.apply(E::reset));
  EXPECT_EQ(m.state(), S::idle);
  EXPECT_FALSE(m.fault_latched());
  EXPECT_TRUE(m.apply(E::arm));
}

TEST(PlaybackState, FaultDuringRampOutStillEndsInFault) {
  PlaybackStateMachine m = machine_in(S::ramp_out);
  EXPECT_FALSE(m.fault_latched());
  ASSERT_TRUE(m.apply(E::fault));
  EXPECT_EQ(m.state(), S::ramp_out);
  ASSERT_TRUE(m.apply(E::ramp_done));
  EXPECT_EQ(m.state(), S::fault);
}

TEST(PlaybackState, NormalEndOfDriveReturnsToIdle) {
  PlaybackStateMachine m = machine_in(S::playing);
  ASSERT_TRUE(m.apply(E::drive_end));
  ASSERT_TRUE(m.apply(E::ramp_done));
  EXPECT_EQ(m.state(), S::idle);
  EXPECT_FALSE(m.fault_latched());
}

TEST(PlaybackState, EstopSkipsTheRampFromEveryState) {
  for (S s : {S::idle, S::armed, S::ramp_in, S::playing, S::ramp_out, S::fault}) {
    PlaybackStateMachine m = machine_in(s);
    ASSERT_TRUE(m.apply(E::estop)) << to_string(s);
    EXPECT_EQ(m.state(), S::fault);
    EXPECT_TRUE(m.estopped());
  }
}

TEST(PlaybackState, RulesSayWhatEachStateAllows) {
  using rigdrive::daemon::CommandSource;
  using rigdrive::daemon::rules;
  EXPECT_FALSE(rules(S::idle).nodes_enabled);
  EXPECT_TRUE(rules(S::idle).accepts_new_drive);
  EXPECT_EQ(rules(S::armed).command, CommandSource::hold);
  EXPECT_EQ(rules(S::playing).command, CommandSource::drive);
  EXPECT_TRUE(rules(S::ramp_in).moving);
  EXPECT_FALSE(rules(S::fault).nodes_enabled);
  for (int s = 0; s < rigdrive::daemon::playback_state_count; ++s) {
    const S st = static_cast<S>(s);
    EXPECT_EQ(rules(st).state, st) << "table rows are in enum order";
    EXPECT_EQ(rigdrive::daemon::parse_playback_state(to_string(st)), st);
  }
  EXPECT_FALSE(rigdrive::daemon::parse_playback_state("PLAY").has_value());
}
