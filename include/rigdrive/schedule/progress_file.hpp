#pragma once
// Where a schedule is, kept on the rig PC as it plays so that nothing is lost to a fault, a stop,
// a daemon restart or a power loss: the schedule, the play to go on with and the sample reached
// in it, the summary file. Each write replaces the file atomically (temporary + fsync + rename),
// so a crash leaves the last whole state, never half of one.
//
// The file is lines of key=value (schedule, plays, next_play, sample, summary, state); a resume
// starts at the beginning of play next_play, the one that was interrupted.

#include <string>

namespace rigdrive::schedule {

struct Progress {
  std::string schedule;       // the schedule file, absolute
  long long plays = 0;        // plays in its plan
  long long next_play = 0;    // the play being played, or to play next
  long long sample = 0;       // reached in it (information: a resume starts the play again)
  std::string summary;        // the per-play summary file
  std::string state = "playing";  // playing, interrupted (fault, stop, restart), done
};

void write_progress(const std::string& path, const Progress& p);
// Throws ScheduleError naming the file when it is missing or malformed.
Progress read_progress(const std::string& path);

}  // namespace rigdrive::schedule
