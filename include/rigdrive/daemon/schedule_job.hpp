#pragma once
// The schedule job (issue 21): a durability schedule (schedule/) played as one continuous
// command. The plan is checked whole before anything moves (schedule_check.hpp), then streamed
// into the RT loop row by row through a hand-off that a feeder thread keeps filled from disk
// (schedule/plan_stream.hpp, from the rows the check wrote to <recording_dir>/schedule/block-<n>.f64): one arm, one ramp in, the plays back to back or joined, one ramp
// out at the end, or wherever a fault or a stop comes.
//
// On the consumer thread (add()) every played tick is counted to its play; when a play's last
// sample has been played its summary line is appended and synced (schedule/play_summary.hpp),
// then the progress file (schedule/progress_file.hpp) moves on to the next play. The progress is
// also rewritten about once a second within a play. Both live in <recording_dir>/schedule/. A
// resume starts at the beginning of the first play the summary does not list. Every
// record_every-th play is also recorded in full (play-<n>.rsp, streamed like a play's recording);
// beyond record_budget_mb the oldest full records are removed, and the log says which.
//
// The schedule runs on its own, not tied to the client that started it; it shares the RT loop
// with the play job, whose arm the engine refuses while a schedule plays (and the other way).
//
// Thread use: run(), resume(), stop(), status_fields() on control client threads; add() on the
// consumer thread; the feeder on its own thread.

#include "rigdrive/daemon/playback_engine.hpp"
#include "rigdrive/daemon/request_board.hpp"
#include "rigdrive/rig/rig_config.hpp"

#include <atomic>
#include <chrono>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

namespace rigdrive::daemon {

// What status and telemetry show of the schedule.
struct ScheduleSnapshot {
  std::string state = "none";  // none, playing, interrupted, done
  std::string schedule;
  long long plays = 0;
  long long plays_done = 0;
  bool from_progress_file = false;  // no schedule ran since the daemon started: what the file says
  long long next_play = 0;          // (from the progress file only)
  long long play = -1;
  std::string entry;
  long long cycle = 0;
  long long repeat = 0;
  long long sample = 0;
  double elapsed_s = 0.0;
  double remaining_s = 0.0;
  double drift_max = 0.0;
  long long warnings = 0;
  long long records_dropped = 0;  // full records removed to keep within record_budget_mb
  std::string end_reason;
};

class ScheduleJob {
 public:
  ScheduleJob(const rig::RigConfig& rig, RequestBoard& board, const EngineStatus& status, std::chrono::milliseconds answer_timeout,
              std::function<void(const std::string&)> log);
  ~ScheduleJob();

  // Each returns the reply line: "ok schedule ..." or "refused ...".
  std::string run(const std::string& schedule_path);
  std::string resume();
  std::string stop();
  // " schedule=... schedule_play=... ..." for the status line (leading space).
  std::string status_fields() const;
  ScheduleSnapshot snapshot() const;

  void add(const TickRecord& r);

  void refuse_new() { refusing_.store(true); }
  void abandon();
  bool idle() const;

  // <recording_dir>/schedule/ and its progress file
  std::string schedule_dir() const;
  std::string progress_path() const;

  struct Session;

 private:
  std::string start(std::unique_ptr<Session> s);
  void feed(Session& s);
  void feeder_main(Session& s);
  void play_done(Session& s, long long play);
  void start_record(Session& s, long long play);
  // The drift reference of a play of `block`: read from disk, or written as this play goes.
  void open_reference(Session& s, int block);
  void finish_record(Session& s, long long play);
  void save_progress(Session& s, long long next_play, long long sample, const char* state);

  rig::RigConfig rig_;
  RequestBoard& board_;
  const EngineStatus& status_;
  std::chrono::milliseconds answer_timeout_;
  std::function<void(const std::string&)> log_;
  std::atomic<bool> refusing_{false};
  std::atomic<bool> abandoned_{false};
  // One run or resume at a time, from its idle check to its start: two at once would write the
  // same checked rows under each other's feet.
  std::mutex starting_;
  mutable std::mutex mutex_;
  std::unique_ptr<Session> session_;  // guarded by mutex_ (the running or last schedule)
  std::thread feeder_;
};

}  // namespace rigdrive::daemon
