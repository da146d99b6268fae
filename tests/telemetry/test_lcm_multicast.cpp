// LCM over real UDP multicast inside a private network namespace: the publisher's self-test
// passes, a subscriber receives every message in order and decodes it with the generated types.
// Also: without the multicast route the self-test fails with a message saying how to fix it.
// If the namespace cannot be made, the test FAILS with the reason.

#include "rigdrive/telemetry/publisher.hpp"

#include "private_netns.hpp"

#include <rigdrive_lcm/sample_t.hpp>

#include <gtest/gtest.h>

#include <thread>

using namespace rigdrive;

namespace {
const std::string url = "udpm://239.255.76.67:7667?ttl=0";

std::vector<std::uint8_t> encode(const rigdrive_lcm::sample_t& m) {
  std::vector<std::uint8_t> b(static_cast<std::size_t>(m.getEncodedSize()));
  m.encode(b.data(), 0, static_cast<int>(b.size()));
  return b;
}
}  // namespace

TEST(LcmMulticast, EverySampleArrivesInOrderInAPrivateNamespace) {
  const std::string failure = test::run_in_private_netns([]() -> std::string {
    telemetry::LcmPublisher publisher(url);  // throws if the self-test fails
    telemetry::LcmSubscriber subscriber(url, telemetry::sample_channel);
    const int count = 500;
    // The subscriber drains on its own thread, as a subscriber process would.
    std::thread receiver([&] {
      for (int tries = 0; tries < 40 && static_cast<int>(subscriber.received().size()) < count; ++tries) subscriber.handle(100);
    });
    for (int i = 0; i < count; ++i) {
      rigdrive_lcm::sample_t m;
      m.utime = 1000 + i;
      m.tick = i;
      m.drive_index = i - 10;
      m.num_actuators = 2;
      m.command_m = {0.001 * i, -0.001 * i};
      m.feedback_m = {0.0, 0.0};
      m.feedback_status = {1, 1};
      m.num_responses = 1;
      m.response = {static_cast<float>(i)};
      m.response_status = {1};
      if (!publisher.publish(telemetry::sample_channel, encode(m))) return "publish failed at " + std::to_string(i);
      // 1 kHz, five times the daemon's 204.8 Hz.
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    receiver.join();
    const auto& got = subscriber.received();
    if (static_cast<int>(got.size()) != count) {
      return "received " + std::to_string(got.size()) + " of " + std::to_string(count) + " samples";
    }
    for (int i = 0; i < count; ++i) {
      rigdrive_lcm::sample_t m;
      if (m.decode(got[static_cast<std::size_t>(i)].data(), 0, static_cast<int>(got[static_cast<std::size_t>(i)].size())) < 0) {
        return "sample " + std::to_string(i) + " does not decode";
      }
      if (m.tick != i || m.command_m.size() != 2 || m.command_m[0] != 0.001 * i || m.response[0] != static_cast<float>(i)) {
        return "sample " + std::to_string(i) + " out of order or wrong (tick " + std::to_string(m.tick) + ")";
      }
    }
    return "";
  });
  EXPECT_EQ(failure, "");
}

TEST(LcmMulticast, SelfTestFailsWithHowToFixItWhenMulticastIsNotRouted) {
  // A namespace with only loopback down-and-unrouted: make it, then take the route away.
  const std::string failure = test::run_in_private_netns([]() -> std::string {
    const int rc = std::system("ip route del 224.0.0.0/4 dev lo 2>/dev/null; ip link set lo down 2>/dev/null");
    (void)rc;
    try {
      telemetry::LcmPublisher publisher(url, 300);
    } catch (const std::runtime_error& e) {
      const std::string what = e.what();
      if (what.find("ip route add 224.0.0.0/4 dev lo") == std::string::npos) return "message lacks the fix: " + what;
      return "";
    }
    return "the self-test passed without a multicast route";
  });
  EXPECT_EQ(failure, "");
}

TEST(MemoryPublisher, KeepsMessagesPerChannel) {
  telemetry::MemoryPublisher p;
  const std::uint8_t a[2] = {1, 2};
  p.publish("A", a);
  p.publish("B", a);
  p.publish("A", a);
  EXPECT_EQ(p.messages().size(), 3U);
  EXPECT_EQ(p.messages_on("A").size(), 2U);
}
