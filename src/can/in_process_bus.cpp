#include "rigdrive/can/in_process_bus.hpp"

#include "rigdrive/rt/clock.hpp"

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <condition_variable>
#include <ctime>
#include <mutex>
#include <stdexcept>

namespace rigdrive::can {
namespace {

class Endpoint;

}  // namespace

struct InProcessBus::Shared {
  std::mutex mutex;
  std::string name;
  std::size_t default_depth = 0;
  std::vector<Endpoint*> endpoints;  // guarded by mutex
  bool down = false;                 // guarded by mutex
  std::atomic<bool> down_flag{false};  // for state() without the lock
};

namespace {

class Endpoint final : public Bus {
 public:
  Endpoint(std::shared_ptr<InProcessBus::Shared> shared, std::vector<FrameFilter> filters,
           std::size_t depth)
      : shared_(std::move(shared)), filters_(std::move(filters)), ring_(depth) {
    std::lock_guard lock(shared_->mutex);
    shared_->endpoints.push_back(this);
  }
  ~Endpoint() override {
    std::lock_guard lock(shared_->mutex);
    auto& eps = shared_->endpoints;
    eps.erase(std::remove(eps.begin(), eps.end(), this), eps.end());
  }

  IoResult send(const Frame& frame, std::chrono::nanoseconds /*timeout*/) noexcept override {
    Frame stamped = frame;
    stamped.timestamp_ns = rt::monotonic_now_ns();
    std::lock_guard lock(shared_->mutex);
    if (shared_->down) {
      last_errno_.store(ENETDOWN, std::memory_order_relaxed);
      return IoResult::bus_down;
    }
    for (Endpoint* other : shared_->endpoints) {
      if (other != this) other->deliver_locked(stamped);
    }
    frames_sent_.fetch_add(1, std::memory_order_relaxed);
    return IoResult::ok;
  }

  IoResult receive(Frame& frame, std::chrono::nanoseconds timeout) noexcept override {
    std::unique_lock lock(shared_->mutex);
    const auto ready = [this] { return count_ > 0 || shared_->down; };
    if (!ready()) {
      if (timeout <= std::chrono::nanoseconds::zero()) return IoResult::timeout;
      if (!readable_.wait_for(lock, timeout, ready)) return IoResult::timeout;
    }
    if (shared_->down) return IoResult::bus_down;
    frame = ring_[head_];
    head_ = (head_ + 1) % ring_.size();
    --count_;
    frames_received_.fetch_add(1, std::memory_order_relaxed);
    return IoResult::ok;
  }

  BusState state() const noexcept override {
    return shared_->down_flag.load(std::memory_order_relaxed) ? BusState::down : BusState::active;
  }

  BusStatistics statistics() const noexcept override {
    BusStatistics s;
    s.frames_sent = frames_sent_.load(std::memory_order_relaxed);
    s.frames_received = frames_received_.load(std::memory_order_relaxed);
    s.rx_dropped = rx_dropped_.load(std::memory_order_relaxed);
    s.last_errno = last_errno_.load(std::memory_order_relaxed);
    return s;
  }

  const std::string& name() const noexcept override { return shared_->name; }

  // Called with shared_->mutex held, by the sending endpoint.
  void deliver_locked(const Frame& frame) noexcept {
    if (!filters_.empty() &&
        std::none_of(filters_.begin(), filters_.end(),
                     [&](const FrameFilter& f) { return f.accepts(frame.id); })) {
      return;
    }
    if (count_ == ring_.size()) {
      rx_dropped_.fetch_add(1, std::memory_order_relaxed);
      return;
    }
    ring_[(head_ + count_) % ring_.size()] = frame;
    ++count_;
    readable_.notify_one();
  }

  void wake_locked() noexcept { readable_.notify_all(); }

 private:
  std::shared_ptr<InProcessBus::Shared> shared_;
  std::vector<FrameFilter> filters_;
  std::vector<Frame> ring_;  // guarded by shared_->mutex, as are head_ and count_
  std::size_t head_ = 0;
  std::size_t count_ = 0;
  std::condition_variable readable_;
  std::atomic<std::uint64_t> frames_sent_{0};
  std::atomic<std::uint64_t> frames_received_{0};
  std::atomic<std::uint64_t> rx_dropped_{0};
  std::atomic<int> last_errno_{0};
};

}  // namespace

InProcessBus::InProcessBus(std::string name, std::size_t queue_depth)
    : shared_(std::make_shared<Shared>()) {
  if (queue_depth == 0) throw std::invalid_argument("InProcessBus: queue depth must be positive");
  shared_->name = std::move(name);
  shared_->default_depth = queue_depth;
}

InProcessBus::~InProcessBus() = default;

std::unique_ptr<Bus> InProcessBus::open(std::vector<FrameFilter> filters, std::size_t queue_depth) {
  return std::make_unique<Endpoint>(shared_, std::move(filters),
                                    queue_depth == 0 ? shared_->default_depth : queue_depth);
}

void InProcessBus::set_down(bool down) {
  std::lock_guard lock(shared_->mutex);
  shared_->down = down;
  shared_->down_flag.store(down, std::memory_order_relaxed);
  for (Endpoint* e : shared_->endpoints) e->wake_locked();
}

}  // namespace rigdrive::can
