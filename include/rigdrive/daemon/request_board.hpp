#pragma once
// Requests to the RT loop with their answers: every request gets an id, the RT side hands back
// {id, done or refused, state} after the tick that handled it (PlaybackEngine's outcomes), and
// the requester waits for its own id with a deadline. Two clients at once each read their own
// outcome, and a stalled RT loop gives a timeout, never an "ok" the loop did not say.
//
// Non-RT only. submit() and wait() from any thread; deliver() from the one thread that consumes
// the engine's outcome hand-off.

#include "rigdrive/daemon/playback_engine.hpp"

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <map>
#include <mutex>
#include <optional>
#include <string>

namespace rigdrive::daemon {

class RequestBoard {
 public:
  explicit RequestBoard(PlaybackEngine& engine) : engine_(engine) {}

  // Queues the request for the next tick; returns its id, or 0 when the engine's queue is full.
  std::uint64_t submit(RequestKind kind, const LoadedDrive* drive = nullptr);
  // The outcome of `id` once the RT side has given it, else nullopt after `timeout`. The id stays
  // awaited after a timeout (wait again, or forget it).
  std::optional<RequestOutcome> wait(std::uint64_t id, std::chrono::milliseconds timeout);
  // Stops waiting for `id`: its outcome, if it ever comes, is dropped.
  void forget(std::uint64_t id);
  // submit + wait: the RT side's word, or nullopt with the reply to send in `failure` (queue
  // full: "refused ..."; no word in time: no_answer()). Nothing stays awaited.
  std::optional<RequestOutcome> ask(RequestKind kind, const LoadedDrive* drive, std::chrono::milliseconds timeout,
                                    std::string& failure);
  void deliver(const RequestOutcome& outcome);

  std::size_t awaited() const;

 private:
  PlaybackEngine& engine_;
  mutable std::mutex mutex_;
  std::condition_variable answered_;
  std::uint64_t next_id_ = 1;                                      // guarded by mutex_
  std::map<std::uint64_t, std::optional<RequestOutcome>> awaited_;  // guarded by mutex_
};

// "timeout no answer from the real-time loop in N ms (state X); the <kind> stays queued ...".
std::string no_answer(RequestKind kind, std::chrono::milliseconds timeout, PlaybackState state);
// "ok <kind> state=X" or "refused <kind> is not allowed in state X".
std::string reply_to(const RequestOutcome& outcome);

}  // namespace rigdrive::daemon
