#pragma once
// The recorder: a non-RT consumer of the RT loop's TickRecords that assembles one playback, from
// ARMED through the ramps to the first tick back in IDLE or FAULT:
//   full    every tick the nodes were enabled: responses, then CMD_<actuator> and FB_<actuator> [m]
//   window  only the PLAYING ticks, so sample i of the response belongs to drive sample i
// A lost answer holds its channel's previous value (RPC III has no NaN) and is counted.
//
// Nothing lost: with a recording file, the full record is streamed to it as the ticks arrive
// (io/rpc3_stream.hpp: PATH.partial, flushed every flush_interval_s, renamed to PATH when the
// playback ends), so a crash of the daemon leaves everything up to the last flush on disk. Memory
// then holds only the play window, which the control socket sends to the client, never the
// whole record. Without a file (tests, offline use) the full record is kept in memory.

#include "rigdrive/daemon/playback_engine.hpp"
#include "rigdrive/io/rpc3.hpp"
#include "rigdrive/io/rpc3_stream.hpp"
#include "rigdrive/signal/time_history.hpp"

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace rigdrive::daemon {

// A response beyond its warning_level for warning_count samples in a row (playback_engine.hpp),
// as the play's result lists it.
struct ResponseWarning {
  int channel = 0;               // index into the rig's responses
  std::uint32_t tick = 0;
  std::int64_t drive_index = -1; // drive sample of that tick, -1 in a ramp
  double value = 0;              // the response on the sample that completed the count
};
// The result lists at most this many warnings (a warning per excursion, and a long drive may
// have thousands); warnings_total counts them all.
inline constexpr std::size_t max_listed_warnings = 100;

struct Recording {
  signal::TimeHistory full;    // empty (0 samples) when the full record went to a file
  signal::TimeHistory window;
  long long full_samples = 0;        // ticks in the full record, in memory or on file
  long long first_play_sample = -1;  // index in the full record of the first PLAYING tick
  long long lost_ticks = 0;          // ticks with any answer missing
  long long missing_drive_samples = 0;  // drive samples never commanded (stopped or faulted early)
  std::uint32_t first_tick = 0;
  bool ended_in_fault = false;
  bool drive_completed = false;      // every drive sample was played
  std::vector<ResponseWarning> warnings;  // the first max_listed_warnings, in order
  long long warnings_total = 0;
  std::string file;                  // the finished recording file, "" when none was written
  std::string file_error;            // why the file could not be written or finished ("" if fine)
};

// Where the full record goes: `path` "" keeps it in memory.
struct RecordingFile {
  std::string path;
  double flush_interval_s = 1.0;
};

class Recorder {
 public:
  // With a file, creates PATH.partial at once and throws io::FileError if it cannot.
  Recorder(const rig::RigConfig& rig, long long drive_samples, RecordingFile file = {});
  ~Recorder();
  Recorder(const Recorder&) = delete;
  Recorder& operator=(const Recorder&) = delete;

  // Returns true when this record completes the recording (the first one back in IDLE or FAULT
  // after the nodes were enabled); the file is then finished. Records before arming are ignored.
  // A file error never throws here: the file is given up (the partial stays as it is), the error
  // is kept for the result, and the play window goes on.
  bool add(const TickRecord& r);
  bool finished() const { return finished_; }
  long long ticks() const { return full_samples_; }
  Recording result() const;

 private:
  void record_file_error(const std::exception& e);
  void update_file_records();

  rig::RigConfig rig_;
  long long drive_samples_;
  int n_ = 0;
  int m_ = 0;
  std::vector<signal::ChannelInfo> info_;
  bool started_ = false;
  bool finished_ = false;
  bool ended_in_fault_ = false;
  std::vector<double> last_;            // held value per channel (lost answers)
  std::vector<double> row_;             // this tick's full-record row
  std::vector<double> full_rows_;       // in-memory full record, row after row (no file only)
  signal::TimeHistory window_;          // preallocated for the drive's length
  long long full_samples_ = 0;
  long long played_ = 0;
  long long first_play_sample_ = -1;
  long long lost_ticks_ = 0;
  std::vector<ResponseWarning> warnings_;
  long long warnings_total_ = 0;
  std::uint32_t first_tick_ = 0;
  std::unique_ptr<io::Rpc3StreamWriter> file_;
  std::string file_path_;
  std::string file_done_;               // final path once closed
  std::string file_error_;
  long long flush_every_ = 1;
};

// The header records RIGDRIVE_* that describe a playback, as both kinds of file carry them.
io::Rpc3Header recording_records(const Recording& rec);

}  // namespace rigdrive::daemon
