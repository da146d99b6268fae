#pragma once
// A block's drive as the daemon plays it: scaled by its level, in the RT layout (sample-major,
// the rig's actuator order, double), written once to a cache file when the schedule is checked,
// then read back a chunk of rows at a time while it plays. So the rig plays exactly the samples
// that passed the check (a drive file replaced mid-run changes nothing), and memory is one chunk
// per drive in use, whatever the drive's length.

#include "rigdrive/signal/time_history.hpp"

#include <string>
#include <vector>

namespace rigdrive::schedule {

// <dir>/block-<n>.f64
std::string block_rows_path(const std::string& dir, int block);

// Writes the `columns` of `scaled` (one per actuator), row after row, to `path` atomically.
void write_block_rows(const std::string& path, const signal::TimeHistory& scaled, const std::vector<Eigen::Index>& columns);

class BlockRows {
 public:
  // Throws ScheduleError when the file cannot be opened or does not hold samples x actuators.
  BlockRows(std::string path, int actuators, long long samples, long long chunk_rows = 4096);
  ~BlockRows();
  BlockRows(const BlockRows&) = delete;
  BlockRows& operator=(const BlockRows&) = delete;

  // Row k (0 <= k < samples); valid until the next call. Throws ScheduleError on a read error.
  const double* row(long long k);
  long long samples() const { return samples_; }
  int actuators() const { return actuators_; }

 private:
  std::string path_;
  int actuators_;
  long long samples_;
  long long chunk_rows_;
  int fd_ = -1;
  std::vector<double> chunk_;
  long long first_ = 0;  // first row in chunk_
  long long count_ = 0;  // rows in chunk_
};

}  // namespace rigdrive::schedule
