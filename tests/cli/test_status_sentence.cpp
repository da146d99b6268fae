// How `rigdrive status` reads for a person: the daemon's status line as sentences (state, counts
// since start, the latched fault in words, the real-time loop's timing); other lines unchanged.
#include "status_sentence.hpp"

#include <gtest/gtest.h>

using rigdrive::cli::status_sentence;

namespace {
const std::string tail =
    " overruns=0 skipped=0 overflows=0 latency_p50_us=12 latency_p99_us=40.5 latency_max_us=95 fifo=1 mlock=1 "
    "interface=vcan0 rate_hz=204.8 actuators=2 responses=2";
}

TEST(StatusSentence, IdleSaysWhatTheRigIsAndHowTheLoopKeepsTime) {
  const std::string s = status_sentence("status state=IDLE tick=0 drive_index=-1 drive_samples=0 ticks=1234 lost_ticks=0 "
                                        "faults=0 last_fault=none response_warnings=0" + tail);
  EXPECT_EQ(s, "rigdrived on vcan0 (204.8 Hz, 2 actuators, 2 response channels) is idle (no drive loaded). Since it "
               "started: 1234 ticks, 0 with an answer lost, 0 faults, 0 response warnings. The real-time loop runs "
               "SCHED_FIFO with its memory locked; wake-up latency 12 us median, 40.5 us at the 99th percentile, 95 us "
               "at most; 0 overruns, 0 periods skipped, 0 records dropped.");
}

TEST(StatusSentence, PlayingSaysWhereAndAFaultSaysWhat) {
  std::string s = status_sentence("status state=PLAYING tick=900 drive_index=1024 drive_samples=4096 ticks=5000 "
                                  "lost_ticks=2 faults=0 last_fault=none response_warnings=1" + tail);
  EXPECT_NE(s.find("rigdrived on vcan0 (204.8 Hz, 2 actuators, 2 response channels) is playing drive sample 1024 of "
                   "4096 (5.0 s of 20.0 s)."),
            std::string::npos)
      << s;
  EXPECT_NE(s.find("2 with an answer lost, 0 faults, 1 response warning."), std::string::npos) << s;
  s = status_sentence("status state=FAULT tick=900 drive_index=-1 drive_samples=4096 ticks=5000 lost_ticks=0 faults=1 "
                      "last_fault=response_abort last_fault_tick=812 last_fault_channel=LEFT_SPINDLE_AZ "
                      "last_fault_unit=m/s^2 last_fault_sample=500 last_fault_value=61.2500023 last_fault_limit=50 "
                      "response_warnings=0" + tail);
  EXPECT_NE(s.find(") is in FAULT, latched until `rigdrive reset`"), std::string::npos) << s;
  EXPECT_NE(s.find("The last fault, not yet reset: the response LEFT_SPINDLE_AZ reached 61.25 m/s^2 at drive sample "
                   "500 (2.44 s), beyond its abort level of 50 m/s^2."),
            std::string::npos)
      << s;
  s = status_sentence("status state=FAULT faults=1 last_fault=feedback_stroke last_fault_node=2 last_fault_actuator=RIGHT_Z"
                      " last_fault_value=0.0512 last_fault_limit=0.05" + tail);
  EXPECT_NE(s.find("an actuator's measured position left its stroke (actuator RIGHT_Z)."), std::string::npos) << s;
  EXPECT_EQ(s.find("last_fault"), std::string::npos) << "no key=value left: " << s;
}

TEST(StatusSentence, ALineOfAnotherKindIsShownAsItIs) {
  EXPECT_EQ(status_sentence("refused uid 65534 is not in group rigdrive"), "refused uid 65534 is not in group rigdrive");
}

TEST(StatusSentence, AScheduleSaysWhereItIsAndHowToGoOn) {
  const std::string head = "status state=PLAYING tick=900 drive_index=10 drive_samples=4096 ticks=5000 lost_ticks=0 "
                           "faults=0 last_fault=none response_warnings=0";
  std::string s = status_sentence(head + " schedule=playing schedule_plays=600 schedule_plays_done=41 schedule_play=41 "
                                  "schedule_entry=belgian schedule_cycle=13 schedule_repeat=2 schedule_sample=10 "
                                  "schedule_elapsed_s=2460.4 schedule_remaining_s=33600 schedule_drift_max=0.031 "
                                  "schedule_warnings=0 schedule_records_dropped=0" + tail);
  EXPECT_NE(s.find(" Schedule: 41 of 600 plays done, playing entry belgian (cycle 13, repeat 2), 2460 s played, "
                   "33600 s to go; the response drifted at most 0.031 from its first play."),
            std::string::npos)
      << s;
  s = status_sentence(head + " schedule=interrupted schedule_plays=600 schedule_next_play=41" + tail);
  EXPECT_NE(s.find(" A schedule was interrupted before play 41 of 600: `rigdrive schedule resume` goes on from there."),
            std::string::npos)
      << s;
  s = status_sentence(head + " schedule=none" + tail);
  EXPECT_EQ(s.find("chedule"), std::string::npos) << s;
}
