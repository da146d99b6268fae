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
