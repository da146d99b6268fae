#pragma once
// The plan as one continuous command, row by row (one row: every actuator's setpoint of one
// tick), for the daemon to stream into the RT loop: each play's drive at its level, back to back
// repeats without a seam, joins tapered (plan.hpp). The rows come from the checked drives' row
// files (block_rows.hpp, written by write_plan_rows or check_plan), a chunk at a time: memory is
// a chunk, whatever the length of the drives and of the schedule.
//
// Each row is tagged with the play it belongs to and its sample in that play's drive; the rows
// of a join belong to the play they lead into, with samples -join .. -1.

#include "rigdrive/rig/rig_config.hpp"
#include "rigdrive/schedule/block_rows.hpp"
#include "rigdrive/schedule/plan.hpp"

#include <cstddef>
#include <memory>
#include <string>
#include <vector>

namespace rigdrive::schedule {

// Writes every block's row file into `dir` (without checking: check_plan does both).
void write_plan_rows(const Plan& plan, const rig::RigConfig& rig, const std::string& dir);

class PlanStream {
 public:
  // Plays from `first_play` on (a resume starts at the interrupted play; no join into it: the
  // daemon's ramp in brings the rig there from hold), from the row files in `rows_dir`. Throws
  // ScheduleError when one is missing or cannot be read.
  PlanStream(const Plan& plan, const rig::RigConfig& rig, std::size_t first_play, std::string rows_dir);

  // Writes the next row (rig.actuators.size() values) to `row`; false when the plan is played out.
  bool next(double* row);
  // Of the row last written:
  std::size_t play() const { return play_; }
  long long sample() const { return sample_; }
  bool last() const { return play_ + 1 == plan_.plays.size() && sample_ + 1 == drive_->samples(); }
  // Rows from `first_play` to the end (joins included).
  long long total_rows() const { return total_rows_; }

 private:
  void enter(std::size_t play);

  const Plan& plan_;
  const rig::RigConfig& rig_;
  std::string rows_dir_;
  std::unique_ptr<BlockRows> drive_;  // the current play's block
  int drive_block_ = -1;
  std::size_t play_ = 0;
  long long sample_ = -1;   // of the row last written
  long long join_left_ = 0; // join rows still to write before play_'s sample 0
  long long join_ = 0;
  std::vector<double> join_from_;
  long long total_rows_ = 0;
  bool started_ = false;
};

}  // namespace rigdrive::schedule
