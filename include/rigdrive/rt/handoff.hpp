#pragma once
// A lock-free single-producer single-consumer hand-off from the RT loop to one non-RT thread
// (recorder, LCM publisher, status), with a counted overflow: when the consumer falls behind, the
// RT side drops the item and counts it instead of waiting or allocating.
//
// Built on moodycamel::ReaderWriterQueue (Debian libreaderwriterqueue-dev): its try_enqueue never
// allocates, and both ends are wait-free for a single producer and a single consumer. The capacity
// is allocated once, in the constructor (non-RT).
//
// RT-safe: push(), overflows(). Consumer side (one non-RT thread): pop(). Any thread: overflows(),
// pushed().

#include <readerwriterqueue/readerwriterqueue.h>

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <type_traits>

namespace rigdrive::rt {

template <typename T>
class Handoff {
  static_assert(std::is_trivially_copyable_v<T>, "hand-off items are copied by the RT loop: keep them plain");

 public:
  // Holds at least `capacity` items (non-RT: allocates).
  explicit Handoff(std::size_t capacity) : queue_(capacity) {}

  // RT-safe. Returns false, and counts an overflow, when the queue is full.
  bool push(const T& item) noexcept {
    if (queue_.try_enqueue(item)) {
      pushed_.store(pushed_.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
      return true;
    }
    overflows_.store(overflows_.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
    return false;
  }
  // Consumer thread only; never blocks.
  bool pop(T& item) noexcept { return queue_.try_dequeue(item); }
  // The item pop() would return next, left in place (consumer side only); nullptr when empty.
  const T* peek() const noexcept { return queue_.peek(); }
  std::size_t size_approx() const noexcept { return queue_.size_approx(); }

  std::uint64_t overflows() const noexcept { return overflows_.load(std::memory_order_relaxed); }
  std::uint64_t pushed() const noexcept { return pushed_.load(std::memory_order_relaxed); }

 private:
  moodycamel::ReaderWriterQueue<T> queue_;
  // Written by the producer only (load + store, no read-modify-write needed), read by anyone.
  std::atomic<std::uint64_t> pushed_{0};
  std::atomic<std::uint64_t> overflows_{0};
};

}  // namespace rigdrive::rt
