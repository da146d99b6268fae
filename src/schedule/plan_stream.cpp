#include "rigdrive/schedule/plan_stream.hpp"

#include "rigdrive/rig/drive_check.hpp"

#include <algorithm>

namespace rigdrive::schedule {

void write_plan_rows(const Plan& plan, const rig::RigConfig& rig, const std::string& dir) {
  for (std::size_t b = 0; b < plan.blocks.size(); ++b) {
    const signal::TimeHistory d = scale_drive(read_block_drive(plan.blocks[b]), plan.blocks[b], rig);
    write_block_rows(block_rows_path(dir, static_cast<int>(b)), d, rig::map_drive_channels(d, rig));
  }
}

PlanStream::PlanStream(const Plan& plan, const rig::RigConfig& rig, std::size_t first_play, std::string rows_dir)
    : plan_(plan), rig_(rig), rows_dir_(std::move(rows_dir)), play_(first_play) {
  if (first_play >= plan.plays.size()) throw ScheduleError(plan.schedule_path + ": no play " + std::to_string(first_play) + " to start at");
  for (std::size_t i = first_play; i < plan.plays.size(); ++i) {
    total_rows_ += plan.blocks[static_cast<std::size_t>(plan.plays[i].block)].samples + (i > first_play ? plan.join_samples(i) : 0);
  }
  const int b = plan.plays[first_play].block;
  drive_ = std::make_unique<BlockRows>(block_rows_path(rows_dir_, b), static_cast<int>(rig.actuators.size()),
                                       plan.blocks[static_cast<std::size_t>(b)].samples);
  drive_block_ = b;
}

// Moves on to `play`: back to back when its block is the one playing, else loads the block and
// sets up the join from the last row written.
void PlanStream::enter(std::size_t play) {
  play_ = play;
  sample_ = -1;
  const int b = plan_.plays[play].block;
  if (b == drive_block_) return;
  const double* last = drive_->row(drive_->samples() - 1);
  join_from_.assign(last, last + drive_->actuators());
  drive_ = std::make_unique<BlockRows>(block_rows_path(rows_dir_, b), drive_->actuators(),
                                       plan_.blocks[static_cast<std::size_t>(b)].samples);
  drive_block_ = b;
  join_ = plan_.join_samples(play);
  join_left_ = join_;
  sample_ = -join_ - 1;
}

bool PlanStream::next(double* row) {
  if (!started_) {
    started_ = true;
  } else if (join_left_ == 0 && sample_ + 1 >= drive_->samples()) {
    if (play_ + 1 >= plan_.plays.size()) return false;
    enter(play_ + 1);
  }
  ++sample_;
  if (join_left_ > 0) {
    const long long k = join_ - join_left_ + 1;
    join_row(join_from_.data(), drive_->row(0), drive_->actuators(), k, join_, row);
    --join_left_;
    return true;
  }
  const double* r = drive_->row(sample_);
  std::copy(r, r + drive_->actuators(), row);
  return true;
}

}  // namespace rigdrive::schedule
