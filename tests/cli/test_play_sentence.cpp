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
