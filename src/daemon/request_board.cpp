#include "rigdrive/daemon/request_board.hpp"

namespace rigdrive::daemon {

std::uint64_t RequestBoard::submit(RequestKind kind, const LoadedDrive* drive) {
  std::lock_guard<std::mutex> lock(mutex_);
  const std::uint64_t id = next_id_++;
  // Registered before the engine can see it: the outcome cannot arrive unawaited.
  awaited_.emplace(id, std::nullopt);
  if (!engine_.request({kind, drive, id})) {
    awaited_.erase(id);
    return 0;
  }
  return id;
}

std::optional<RequestOutcome> RequestBoard::wait(std::uint64_t id, std::chrono::milliseconds timeout) {
  std::unique_lock<std::mutex> lock(mutex_);
  const auto it = awaited_.find(id);
  if (it == awaited_.end()) return std::nullopt;
  if (!answered_.wait_for(lock, timeout, [&] { return it->second.has_value(); })) return std::nullopt;
  const RequestOutcome o = *it->second;
  awaited_.erase(it);
  return o;
}

void RequestBoard::forget(std::uint64_t id) {
  std::lock_guard<std::mutex> lock(mutex_);
  awaited_.erase(id);
}

std::optional<RequestOutcome> RequestBoard::ask(RequestKind kind, const LoadedDrive* drive,
                                                std::chrono::milliseconds timeout, std::string& failure) {
  const std::uint64_t id = submit(kind, drive);
  const PlaybackState now = engine_.status().state.load();
  if (id == 0) {
    failure = "refused the real-time loop's request queue is full (state " + std::string(to_string(now)) + ")";
    return std::nullopt;
  }
  std::optional<RequestOutcome> o = wait(id, timeout);
  if (!o) {
    forget(id);
    failure = no_answer(kind, timeout, engine_.status().state.load());
  }
  return o;
}

std::string no_answer(RequestKind kind, std::chrono::milliseconds timeout, PlaybackState state) {
  std::string why = "timeout no answer from the real-time loop in " + std::to_string(timeout.count()) + " ms (state " +
                    std::string(to_string(state)) + "); the " + std::string(to_string(kind)) +
                    " stays queued and is carried out if the loop resumes";
  if (kind == RequestKind::estop) why += " (use the rig's hardware emergency stop)";
  return why;
}

std::string reply_to(const RequestOutcome& o) {
  const std::string verb(to_string(o.kind));
  if (o.done) return "ok " + verb + " state=" + std::string(to_string(o.after));
  if (o.refusal == Refusal::bad_drive) return "refused " + verb + ": the drive does not fit the rig";
  return "refused " + verb + " is not allowed in state " + std::string(to_string(o.before));
}

void RequestBoard::deliver(const RequestOutcome& outcome) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const auto it = awaited_.find(outcome.id);
    if (it == awaited_.end()) return;
    it->second = outcome;
  }
  answered_.notify_all();
}

std::size_t RequestBoard::awaited() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return awaited_.size();
}

}  // namespace rigdrive::daemon
