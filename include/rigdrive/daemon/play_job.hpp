#pragma once
// The play job: the daemon's one play slot. A drive comes in over the control socket (refused
// before a byte is read when it announces more than the rig takes, then streamed in, read and
// checked against the rig), is armed and started on the RT loop's word (request_board.hpp), is
// recorded while it plays (recorder.hpp, fed by the consumer thread through add()), and its
// result goes out to the client.
//
// The play's outcome never depends on the client: a client that stops reading is dropped (the
// channel's send stall limit) and the play goes on, recorded; the slot is freed as soon as the
// recording is complete, before the result travels. An arm the RT loop does not answer in time
// is followed at once by a disarm, so the loop handles both in one tick and nothing moves.
//
// Thread use: play() on a control client's thread, add() on the consumer thread, the rest anywhere.

#include "rigdrive/daemon/recorder.hpp"
#include "rigdrive/daemon/request_board.hpp"
#include "rigdrive/link/control_protocol.hpp"
#include "rigdrive/rig/rig_config.hpp"

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <functional>
#include <memory>
#include <mutex>
#include <string>

namespace rigdrive::daemon {

// The most bytes a `play` may announce for `rig` (playback.max_drive_s at the rig's rate, every
// channel as 4-byte values, RPC III padding and header): a larger announcement is refused before
// a byte of it is read.
std::size_t max_drive_bytes(const rig::RigConfig& rig);

class PlayJob {
 public:
  PlayJob(const rig::RigConfig& rig, RequestBoard& board, const EngineStatus& status, std::chrono::milliseconds answer_timeout,
          std::function<void(const std::string&)> log);

  // Serves one `play <bytes>` on `ch`; false when the connection must end (the bytes were not
  // consumed, or the client is gone).
  bool play(link::LineChannel& ch, std::size_t drive_bytes);
  // Consumer thread: one tick of the RT loop for the running play's recorder.
  void add(const TickRecord& r);

  // Shutdown asked: new plays are refused, one between arm and start is disarmed.
  void refuse_new() { refusing_.store(true); }
  // The RT loop has stopped: every wait in play() gives up (the drive is no longer read).
  void abandon() {
    abandoned_.store(true);
    cv_.notify_all();
  }
  // No play in the slot and no result on its way to a client.
  bool idle() const;

 private:
  std::string next_recording_path();
  void release();
  template <typename Pred>
  bool wait_for(Pred pred, std::chrono::milliseconds timeout);

  rig::RigConfig rig_;
  RequestBoard& board_;
  const EngineStatus& status_;
  std::chrono::milliseconds answer_timeout_;
  std::function<void(const std::string&)> log_;
  std::atomic<bool> refusing_{false};
  std::atomic<bool> abandoned_{false};
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  std::unique_ptr<Recorder> recorder_;  // guarded by mutex_
  bool active_ = false;                 // guarded by mutex_
  long long recordings_ = 0;            // guarded by mutex_
  std::atomic<int> results_in_flight_{0};
};

}  // namespace rigdrive::daemon
