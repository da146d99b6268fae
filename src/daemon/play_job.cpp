#include "rigdrive/daemon/play_job.hpp"

#include "rigdrive/daemon/fault_fields.hpp"
#include "rigdrive/io/rpc3.hpp"
#include "rigdrive/link/control_messages.hpp"
#include "rigdrive/rig/drive_check.hpp"
#include "rigdrive/rt/clock.hpp"

#include <cmath>
#include <ctime>
#include <filesystem>
#include <sstream>
#include <thread>

namespace rigdrive::daemon {

// Every channel a drive may carry (the actuators, and room for as many channels the rig ignores
// as it has responses, plus two) as 4-byte values for max_drive_s, padded by 4096 samples per
// channel (RPC III groups), plus 256 KiB of header. Computed in double: no overflow to wrap.
std::size_t max_drive_bytes(const rig::RigConfig& rig) {
  const double samples = std::ceil(rig.max_drive_s * rig.sample_rate_hz) + 4096.0;
  const double channels = static_cast<double>(rig.actuators.size() + rig.responses.size()) + 2.0;
  const double bytes = 256.0 * 1024.0 + channels * samples * 4.0;
  return bytes >= static_cast<double>(link::max_blob_bytes) ? link::max_blob_bytes : static_cast<std::size_t>(bytes);
}

PlayJob::PlayJob(const rig::RigConfig& rig, RequestBoard& board, const EngineStatus& status,
                 std::chrono::milliseconds answer_timeout, std::function<void(const std::string&)> log)
    : rig_(rig), board_(board), status_(status), answer_timeout_(answer_timeout), log_(std::move(log)) {}

void PlayJob::add(const TickRecord& r) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (recorder_ && recorder_->add(r)) cv_.notify_all();
}

bool PlayJob::idle() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return !active_ && results_in_flight_.load() == 0;
}

// Waits until `pred` holds, `timeout` passes or the job is abandoned.
template <typename Pred>
bool PlayJob::wait_for(Pred pred, std::chrono::milliseconds timeout) {
  const auto give_up = std::chrono::steady_clock::now() + timeout;
  while (!pred()) {
    if (std::chrono::steady_clock::now() >= give_up || abandoned_.load()) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return true;
}

void PlayJob::release() {
  std::lock_guard<std::mutex> lock(mutex_);
  active_ = false;
  recorder_.reset();
  cv_.notify_all();
}

// Serves one `play <bytes>`; returns false when the connection must end (bytes not consumed).
bool PlayJob::play(link::LineChannel& ch, std::size_t drive_bytes) {
  const std::size_t limit = max_drive_bytes(rig_);
  if (drive_bytes > limit) {
    ch.send_line("refused the drive is " + std::to_string(drive_bytes) + " bytes, more than this rig takes (" +
                 std::to_string(limit) + " bytes: playback.max_drive_s = " + link::exact_text(rig_.max_drive_s) + " s at " +
                 link::exact_text(rig_.sample_rate_hz) + " Hz)");
    return false;
  }
  const std::vector<std::uint8_t> blob = ch.read_blob(drive_bytes);
  signal::TimeHistory drive;
  try {
    drive = io::read_rpc3_from_memory(blob, "the drive sent over the control socket").history;
  } catch (const std::exception& e) {
    ch.send_line(std::string("refused cannot read the drive: ") + e.what());
    return true;
  }
  std::optional<rig::DriveRefusal> refusal;
  try {
    refusal = rig::check_drive(drive, rig_);
  } catch (const std::exception& e) {
    ch.send_line(std::string("refused ") + e.what());
    return true;
  }
  if (refusal) {
    ch.send_line("refused " + refusal->message());
    return true;
  }
  if (static_cast<double>(drive.samples()) > rig_.max_drive_s * rig_.sample_rate_hz + 0.5) {
    ch.send_line("refused the drive is " + link::exact_text(static_cast<double>(drive.samples()) / rig_.sample_rate_hz) +
                 " s long, longer than playback.max_drive_s = " + link::exact_text(rig_.max_drive_s) + " s");
    return true;
  }
  if (refusing_.load()) {
    ch.send_line("refused the daemon is shutting down");
    return true;
  }
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (active_) {
      ch.send_line("refused another drive is playing");
      return true;
    }
    RecordingFile file;
    if (!rig_.recording_dir.empty()) {
      file.path = next_recording_path();
      file.flush_interval_s = rig_.recording_flush_s;
    }
    try {
      recorder_ = std::make_unique<Recorder>(rig_, drive.samples(), file);
    } catch (const std::exception& e) {
      ch.send_line(std::string("refused cannot record: ") + e.what());
      return true;
    }
    active_ = true;
  }
  // The slot is freed once, on every way out or as soon as the recording is complete; never
  // again later, when it may already be the next play's. The drive outlives the engine's use of
  // it (see below).
  struct JobEnd {
    PlayJob& d;
    bool released = false;
    void now() {
      if (!released) d.release();
      released = true;
    }
    ~JobEnd() { now(); }
  } job_end{*this};
  const LoadedDrive loaded = load_drive(drive, rig_);
  const EngineStatus& st = status_;
  const std::uint64_t arm_id = board_.submit(RequestKind::arm, &loaded);
  if (arm_id == 0) {
    ch.send_line("refused the real-time loop's request queue is full (state " + std::string(to_string(st.state.load())) + ")");
    return true;
  }
  std::optional<RequestOutcome> armed = board_.wait(arm_id, answer_timeout_);
  if (!armed) {
    // The loop may still take the arm when it resumes: queue a disarm right behind it, so both
    // are handled in the same tick and no command with ENABLE goes out for a play the client
    // was told is not played. The drive may go once the loop has handled the disarm.
    board_.forget(arm_id);
    const std::uint64_t disarm_id = board_.submit(RequestKind::disarm);
    ch.send_line(no_answer(RequestKind::arm, answer_timeout_, st.state.load()) + "; the drive is not played (a disarm is queued behind it)");
    while (disarm_id != 0 && !abandoned_.load() && !board_.wait(disarm_id, std::chrono::milliseconds(200))) {
    }
    board_.forget(disarm_id);
    return false;
  }
  if (!armed->done) {
    // Not armed: a latched FAULT (needs reset), or another state. The engine never holds the
    // drive pointer unless armed, so returning is safe.
    const PlaybackState s = armed->before;
    ch.send_line(std::string("refused cannot arm in state ") + std::string(to_string(s)) +
                 (s == PlaybackState::fault ? " (run `rigdrive reset`)" : ""));
    return true;
  }
  bool client_gone = false;
  std::string failure;
  if (refusing_.load()) {
    // SIGTERM between arm and start: the shutdown disarms; do not start behind its back.
    ch.send_line("refused the daemon is shutting down");
    client_gone = true;
    board_.forget(board_.submit(RequestKind::disarm));
  }
  const std::optional<RequestOutcome> started =
      client_gone ? std::nullopt : board_.ask(RequestKind::start, nullptr, answer_timeout_, failure);
  if (!client_gone && (!started || !started->done)) {
    // No word or refused (a fault in between): make sure it does not start later, then let
    // the recording end as the loop goes back to rest.
    ch.send_line(started ? "refused cannot start in state " + std::string(to_string(started->before)) : failure);
    client_gone = true;
    board_.forget(board_.submit(RequestKind::stop));
  }
  // Progress while the recorder fills; the drive stays alive until the engine is back at rest
  // (the recorder finishes on the first tick back in IDLE or FAULT).
  for (;;) {
    {
      std::unique_lock<std::mutex> lock(mutex_);
      if (cv_.wait_for(lock, std::chrono::milliseconds(100), [&] { return recorder_->finished(); })) break;
    }
    if (abandoned_.load()) return false;
    if (!client_gone) {
      try {
        ch.send_line("progress " + std::to_string(st.drive_index.load()) + " " + std::to_string(loaded.samples) + " " +
                     std::string(to_string(st.state.load())));
      } catch (const std::exception& e) {
        client_gone = true;  // keep playing: the rig ramps out on its own schedule, not the client's
        log_(std::string("rigdrived: the playing client is gone (") + e.what() + "); the play goes on and is recorded");
      }
    }
  }
  wait_for([&] { return !rules(st.state.load()).nodes_enabled; }, std::chrono::milliseconds(5000));
  Recording rec;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    rec = recorder_->result();
  }
  // The play has ended: the next one may start while this result travels to a slow client.
  if (client_gone) return false;
  ++results_in_flight_;
  struct InFlight {
    std::atomic<int>& n;
    ~InFlight() { --n; }
  } in_flight{results_in_flight_};
  job_end.now();
  const char* outcome = rec.ended_in_fault ? "fault" : (rec.drive_completed ? "ok" : "stopped");
  std::ostringstream done;
  done << "done " << outcome << " lost=" << rec.lost_ticks << " samples=" << rec.window.samples()
       << " missing=" << rec.missing_drive_samples << last_fault_fields(st, rig_) << " warnings=" << rec.warnings_total;
  // Where the full record is (or why it is not): the client shows the line as it is.
  if (!rec.file.empty()) done << " recording=" << rec.file;
  if (!rec.file_error.empty()) {
    std::string why = rec.file_error;
    for (char& c : why) {
      if (c == '\n') c = ' ';
    }
    done << " recording_error=" << why;
  }
  // The warnings first (at most max_listed_warnings; "done" counts them all): a client that does
  // not know the word skips the lines.
  for (const ResponseWarning& w : rec.warnings) ch.send_line(warning_line(w, rig_));
  ch.send_line(done.str());
  // The client gets the play window (sample i belongs to drive sample i), or, for a playback
  // that never reached PLAYING and was kept in memory, the ramps.
  io::Rpc3WriteOptions o;
  o.floating_point = true;
  o.time_type = io::Rpc3TimeType::Response;
  o.operation = "rigdrived";
  o.extra = recording_records(rec);
  o.extra.erase("RIGDRIVE_FIRST_PLAY_SAMPLE");
  const signal::TimeHistory& h = rec.window.samples() > 0 ? rec.window : rec.full;
  const std::vector<std::uint8_t> bytes = h.samples() > 0 ? io::encode_rpc3(h, o) : std::vector<std::uint8_t>{};
  ch.send_line("file " + std::to_string(bytes.size()));
  ch.send_blob(bytes);
  return true;
}

// <recording_dir>/play-<UTC time>-<n>.rsp: sortable by time, unique within a daemon's life
// (two playbacks in one second differ by n) and across restarts (the time moves on).
std::string PlayJob::next_recording_path() {
  return (std::filesystem::path(rig_.recording_dir) /
          ("play-" + rt::utc_stamp(std::time(nullptr)) + "-" + std::to_string(++recordings_) + ".rsp"))
      .string();
}

}  // namespace rigdrive::daemon
