// How `rigdrive play` ends, for a person: the daemon's done line as a sentence that says what
// happened, at which second of the drive, what the rig did and where the record is.
#include "play_sentence.hpp"

#include <gtest/gtest.h>

using rigdrive::cli::play_sentence;

TEST(PlaySentence, AFaultSaysWhenWhyWhatTheRigDidAndWhereTheRecordIs) {
  // The line: a play that lost the heartbeat 679 samples (3.3 s at 204.8 Hz) in.
  const std::string s = play_sentence(
      "done fault lost=207 samples=679 missing=3417 last_fault=heartbeat_lost recording=/var/lib/rigdrive/play-1.rsp",
      204.8, 4096, "x.rsp");
  EXPECT_NE(s.find("The play stopped in a fault 3.3 s into the drive (sample 679 of 4096): a node's heartbeat was lost."),
            std::string::npos)
      << s;
  EXPECT_NE(s.find("The rig ramped to its hold position and disabled; 3417 samples of the drive were not played, 207 ticks were lost."),
            std::string::npos)
      << s;
  EXPECT_NE(s.find("rigdrive reset"), std::string::npos) << s;
  EXPECT_NE(s.find("The response is in x.rsp. The daemon's full record is /var/lib/rigdrive/play-1.rsp."), std::string::npos) << s;
  EXPECT_EQ(s.find("lost="), std::string::npos) << "no key=value left in the sentence: " << s;
}

TEST(PlaySentence, ACompletePlayAndAStoppedOne) {
  const std::string ok = play_sentence("done ok lost=0 samples=2048 missing=0 last_fault=none", 204.8, 2048, "r.rsp");
  EXPECT_EQ(ok, "The drive played to its end (10.0 s) and the rig ramped back to its hold position, with no tick lost. "
                "The response is in r.rsp.");
  const std::string stopped = play_sentence("done stopped lost=1 samples=1024 missing=1024 last_fault=none", 204.8, 2048, "");
  EXPECT_EQ(stopped, "The play was stopped 5.0 s into the drive (sample 1024 of 2048) and the rig ramped to its hold "
                     "position; 1024 samples of the drive were not played.");
  // A line this client does not know is shown as it is.
  EXPECT_EQ(play_sentence("done later lost=0", 204.8, 10, ""), "done later lost=0");
}

TEST(PlaySentence, AResponseAbortNamesTheChannelTheSampleAndTheValue) {
  const std::string s = play_sentence(
      "done fault lost=0 samples=501 missing=3595 last_fault=response_abort last_fault_tick=812 "
      "last_fault_channel=LEFT_SPINDLE_AZ last_fault_unit=m/s^2 last_fault_sample=500 last_fault_value=61.2500023 "
      "last_fault_limit=50 warnings=0",
      204.8, 4096, "x.rsp");
  EXPECT_NE(s.find("The play stopped in a fault 2.4 s into the drive (sample 501 of 4096): the response LEFT_SPINDLE_AZ "
                   "reached 61.25 m/s^2 at drive sample 500 (2.44 s), beyond its abort level of 50 m/s^2."),
            std::string::npos)
      << s;
  EXPECT_EQ(s.find("warning"), std::string::npos) << "no warnings, none said: " << s;
  EXPECT_EQ(s.find('='), std::string::npos) << "no key=value left: " << s;
}

TEST(PlaySentence, WarningsAreSaidAfterWhatHappenedAndCountedBeyondFive) {
  std::vector<std::string> lines;
  for (int i = 0; i < 7; ++i) {
    lines.push_back("warning channel=RIGHT_SPINDLE_AZ unit=m/s^2 tick=" + std::to_string(100 + i) + " sample=" +
                    std::to_string(80 + i) + " second=0.4 value=31.5 level=30");
  }
  lines.push_back("warning channel=RIGHT_SPINDLE_AZ unit=m/s^2 tick=3 value=-30.5 level=30");
  const std::string s =
      play_sentence("done ok lost=0 samples=2048 missing=0 last_fault=none warnings=8", 204.8, 2048, "r.rsp", lines);
  EXPECT_NE(s.find("with no tick lost. There were 8 response warnings: RIGHT_SPINDLE_AZ reached 31.5 m/s^2 at drive "
                   "sample 80 (0.40 s), beyond its warning level of 30 m/s^2; "),
            std::string::npos)
      << s;
  EXPECT_NE(s.find("; and 3 more (--key-value lists up to 100). The response is in r.rsp."), std::string::npos) << s;
  const std::string one = play_sentence("done ok lost=0 samples=2048 missing=0 last_fault=none warnings=1", 204.8, 2048,
                                        "", {lines.back()});
  EXPECT_NE(one.find("There was 1 response warning: RIGHT_SPINDLE_AZ reached -30.5 m/s^2 in a ramp (tick 3), beyond its "
                     "warning level of 30 m/s^2."),
            std::string::npos)
      << one;
}
