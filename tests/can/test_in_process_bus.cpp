#include "rigdrive/can/in_process_bus.hpp"
#include "rigdrive/can/protocol.hpp"
#include "rigdrive/can/socketcan_bus.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <stdexcept>
#include <thread>

using namespace rigdrive::can;
using namespace std::chrono_literals;

TEST(InProcessBus, BroadcastsToEveryOtherEndpointNotToItself) {
  InProcessBus bus("test0");
  auto a = bus.open();
  auto b = bus.open();
  auto c = bus.open();
  ASSERT_EQ(a->send(encode(Sync{42}), 1ms), IoResult::ok);
  Frame f;
  ASSERT_EQ(b->receive(f, 100ms), IoResult::ok);
  EXPECT_TRUE(same_on_wire(f, encode(Sync{42})));
  EXPECT_GT(f.timestamp_ns, 0);
  ASSERT_EQ(c->receive(f, 100ms), IoResult::ok);
  EXPECT_EQ(a->receive(f, 0ns), IoResult::timeout);
  EXPECT_EQ(a->statistics().frames_sent, 1U);
  EXPECT_EQ(b->statistics().frames_received, 1U);
  EXPECT_EQ(b->name(), "test0");
}

TEST(InProcessBus, FiltersSelectIdentifiers) {
  InProcessBus bus;
  auto host = bus.open();
  // FEEDBACK 0x180..0x1FF only.
  auto fb_only = bus.open({FrameFilter{0x180, 0x780}});
  host->send(encode(Sync{1}), 1ms);
  host->send(encode(Feedback{2, 5, 1, 0}), 1ms);
  host->send(encode(Command{2, 5, 1, 0}), 1ms);
  Frame f;
  ASSERT_EQ(fb_only->receive(f, 100ms), IoResult::ok);
  EXPECT_EQ(f.id, 0x182U);
  EXPECT_EQ(fb_only->receive(f, 1ms), IoResult::timeout);
}

TEST(InProcessBus, ReceiveTimesOutAfterTheTimeout) {
  InProcessBus bus;
  auto a = bus.open();
  Frame f;
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_EQ(a->receive(f, 20ms), IoResult::timeout);
  const auto waited = std::chrono::steady_clock::now() - t0;
  EXPECT_GE(waited, 20ms);
  EXPECT_LT(waited, 500ms);
}

TEST(InProcessBus, FullQueueDropsAndCounts) {
  InProcessBus bus("q", 8);
  auto tx = bus.open();
  auto rx = bus.open();
  for (std::uint32_t t = 0; t < 20; ++t) ASSERT_EQ(tx->send(encode(Sync{t}), 1ms), IoResult::ok);
  EXPECT_EQ(rx->statistics().rx_dropped, 12U);
  Frame f;
  Sync s;
  for (std::uint32_t t = 0; t < 8; ++t) {
    ASSERT_EQ(rx->receive(f, 1ms), IoResult::ok);
    ASSERT_EQ(decode(f, s), DecodeError::none);
    EXPECT_EQ(s.tick, t);  // the oldest are kept, in order
  }
}

TEST(InProcessBus, DownIsReportedNotSpunOn) {
  InProcessBus bus;
  auto a = bus.open();
  auto b = bus.open();
  std::thread waker([&] {
    std::this_thread::sleep_for(20ms);
    bus.set_down(true);
  });
  Frame f;
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_EQ(b->receive(f, 5s), IoResult::bus_down);  // a blocked receive wakes up
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 2s);
  waker.join();
  EXPECT_EQ(a->send(encode(Sync{1}), 1ms), IoResult::bus_down);
  EXPECT_EQ(a->state(), BusState::down);
  bus.set_down(false);
  EXPECT_EQ(a->state(), BusState::active);
  EXPECT_EQ(a->send(encode(Sync{2}), 1ms), IoResult::ok);
  EXPECT_EQ(b->receive(f, 100ms), IoResult::ok);
}

TEST(InProcessBus, ConcurrentSendersKeepEachSendersOrder) {
  InProcessBus bus("mt", 100000);
  auto rx = bus.open();
  constexpr int per_sender = 5000;
  std::vector<std::thread> senders;
  for (int s = 1; s <= 3; ++s) {
    senders.emplace_back([&bus, s] {
      auto tx = bus.open();
      for (int i = 0; i < per_sender; ++i) {
        tx->send(encode(Feedback{static_cast<std::uint8_t>(s), i, 0, 0}), 1ms);
      }
    });
  }
  int next[4] = {0, 0, 0, 0};
  Frame f;
  Feedback fb;
  for (int n = 0; n < 3 * per_sender; ++n) {
    ASSERT_EQ(rx->receive(f, 5s), IoResult::ok);
    ASSERT_EQ(decode(f, fb), DecodeError::none);
    ASSERT_EQ(fb.position_counts, next[fb.actuator]++);
  }
  for (auto& t : senders) t.join();
  EXPECT_EQ(rx->statistics().rx_dropped, 0U);
}

// On this machine (no CAN in the kernel) or with a name that does not exist, opening fails with
// a message that says what is wrong; on a CAN-capable kernel the interface is missing instead.
TEST(SocketCanBus, MissingCanOrInterfaceGivesAClearError) {
  try {
    SocketCanBus bus(SocketCanOptions{"rdnone0", {}, false, true, 0});
    FAIL() << "opened a CAN interface that does not exist";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    const bool no_can = what.find("socket(PF_CAN) failed") != std::string::npos &&
                        what.find("no CAN support") != std::string::npos &&
                        what.find("tests/vm") != std::string::npos;
    const bool no_if = what.find("CAN interface 'rdnone0' does not exist") != std::string::npos;
    EXPECT_TRUE(no_can || no_if) << what;
  }
  EXPECT_THROW(SocketCanBus(SocketCanOptions{"a-name-longer-than-15", {}, false, true, 0}),
               std::runtime_error);
}
