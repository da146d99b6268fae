#pragma once
// A schedule unrolled into the plays the rig makes, in order: one Play per repeat of a drive, with
// the loops and the whole cycle's repeats written out. The plan is what the daemon plays, what
// progress counts (a play's ordinal) and what `rigdrive schedule show` prints.
//
// Between two plays: the same block twice in a row is back to back (the drive's last sample, then
// its first, no ramp); any other change is a join of the incoming entry's join_s, a raised-cosine
// taper from the previous drive's last sample to the next drive's first (0 s: a step, which the
// schedule check then holds against the limits like any other pair of samples).

#include "rigdrive/rig/rig_config.hpp"
#include "rigdrive/schedule/schedule_file.hpp"
#include "rigdrive/signal/time_history.hpp"

#include <string>
#include <vector>

namespace rigdrive::schedule {

// A drive entry with the level of the loops around it folded in.
struct Block {
  std::string label;       // the entry's label in the file
  std::string drive;       // resolved path
  std::string drive_text;  // as written
  double level = 1.0;      // the entry's level times its loops' levels
  double join_s = 0.0;
  long long samples = 0;   // filled by measure_blocks()
  double sample_rate_hz = 0.0;
};

struct Play {
  int block = 0;
  long long pass = 0;    // this block's plays before this one (0: the first, drift's reference)
  long long repeat = 0;  // 0-based within the entry's run of repeats
  long long cycle = 0;   // 0-based pass through the whole schedule
};

struct Plan {
  std::string schedule_path;
  std::vector<Block> blocks;
  std::vector<Play> plays;
  double drift_warning = 0.0;
  double drift_stop = 0.0;
  long long record_every = 0;
  double record_budget_mb = 1024;
  // Samples of the join into play i (0 for back to back and for the first play).
  long long join_samples(std::size_t i) const;
};

// The most plays a plan holds (progress and summaries count plays one by one).
inline constexpr std::size_t max_plays = 1000000;

// Unrolls; throws ScheduleError beyond max_plays.
Plan make_plan(const Schedule& s);
// Reads each block's drive once for its length and rate (throws ScheduleError naming entry and
// file when one cannot be read, or when the drives disagree on the rate).
void measure_blocks(Plan& plan);

// Seconds of drive, joins included, and of the ramps when `rig` is given (ramp in, ramp out).
double plan_seconds(const Plan& plan, const rig::RigConfig* rig = nullptr);
// The printed plan: one line per entry (drive, level, repeats, each play's and the run's
// seconds), then the plays and the total duration.
std::string describe(const Plan& plan, const Schedule& s, const rig::RigConfig* rig = nullptr);

// A block's drive as in the file, and scaled about each actuator's hold position by the block's
// level. Throw ScheduleError naming entry and file.
signal::TimeHistory read_block_drive(const Block& b);  // as in the file
signal::TimeHistory scale_drive(signal::TimeHistory drive, const Block& b, const rig::RigConfig& rig);  // in place

// The raised-cosine taper of `samples` rows from `from` to `to` (both excluded): row k (1-based)
// is from + (to - from) (1 - cos(pi k / (samples + 1))) / 2.
void join_row(const double* from, const double* to, int actuators, long long k, long long samples, double* out);

}  // namespace rigdrive::schedule
