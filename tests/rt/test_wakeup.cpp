// rt::Wakeup: a signal wakes the waiting consumer at once and is consumed by that wait; without
// one the wait times out after its timeout; signals from another thread are not lost.

#include "rigdrive/rt/wakeup.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <thread>

using namespace std::chrono_literals;

TEST(Wakeup, ASignalWakesOnceAndNoSignalTimesOut) {
  rigdrive::rt::Wakeup w;
  auto t0 = std::chrono::steady_clock::now();
  EXPECT_FALSE(w.wait_for(50ms));
  EXPECT_GE(std::chrono::steady_clock::now() - t0, 50ms);
  w.signal();
  w.signal();  // two signals before the wait: one wake-up, both consumed
  t0 = std::chrono::steady_clock::now();
  EXPECT_TRUE(w.wait_for(1000ms));
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 500ms);
  EXPECT_FALSE(w.wait_for(20ms));
}

TEST(Wakeup, ASignalFromAnotherThreadEndsTheWait) {
  rigdrive::rt::Wakeup w;
  std::thread t([&] {
    std::this_thread::sleep_for(50ms);
    w.signal();
  });
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_TRUE(w.wait_for(5000ms));
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 2000ms);
  t.join();
}
