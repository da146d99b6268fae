#pragma once
// The recorder: a non-RT consumer of the RT loop's TickRecords that assembles one playback, from
// ARMED through the ramps to the first tick back in IDLE or FAULT, into time histories:
//   full    every tick the nodes were enabled: responses, then CMD_<actuator> and FB_<actuator> [m]
//   window  only the PLAYING ticks, so sample i of the response belongs to drive sample i
// A lost answer holds its channel's previous value (RPC III has no NaN) and is counted.

#include "rigdrive/daemon/playback_engine.hpp"
#include "rigdrive/io/rpc3.hpp"
#include "rigdrive/signal/time_history.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace rigdrive::daemon {

struct Recording {
  signal::TimeHistory full;
  signal::TimeHistory window;
  long long first_play_sample = -1;  // index in `full` of the first PLAYING tick
  long long lost_ticks = 0;          // ticks with any answer missing
  long long missing_drive_samples = 0;  // drive samples never commanded (stopped or faulted early)
  std::uint32_t first_tick = 0;
  bool ended_in_fault = false;
  bool drive_completed = false;      // every drive sample was played
};

class Recorder {
 public:
  Recorder(const RigConfig& rig, long long drive_samples);

  // Returns true when this record completes the recording (the first one back in IDLE or FAULT
  // after the nodes were enabled). Records before arming are ignored.
  bool add(const TickRecord& r);
  bool finished() const { return finished_; }
  long long ticks() const { return static_cast<long long>(ticks_.size()); }
  Recording result() const;

 private:
  RigConfig rig_;
  long long drive_samples_;
  bool started_ = false;
  bool finished_ = false;
  bool ended_in_fault_ = false;
  std::vector<TickRecord> ticks_;
};

// Writes the recording as RPC III: `path` gets the play window (TIME_TYPE RESPONSE), and, when
// `full_path` is not empty, the full record with the ramps. Header records RIGDRIVE_* say how the
// playback went (lost ticks, completed, fault). Atomic (temp file, fsync, rename).
void write_recording(const Recording& rec, const std::string& path, const std::string& full_path);

}  // namespace rigdrive::daemon
