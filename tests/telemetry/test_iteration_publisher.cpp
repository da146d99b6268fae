// Campaign iterations on LCM: a subscriber written against the generated iteration_t receives
// every iteration of a campaign, in order, over real UDP multicast in a private network
// namespace, with the m_i table as published. Also: the report built from a control::iterate()
// step, the maximum that keeps NaN, and bad reports refused before anything is sent.

#include "rigdrive/control/iteration.hpp"
#include "rigdrive/telemetry/iteration_publisher.hpp"

#include "private_netns.hpp"

#include <rigdrive_lcm/iteration_t.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <thread>

using namespace rigdrive;

namespace {

const std::string url = "udpm://239.255.76.67:7667?ttl=0";

telemetry::IterationReport report(int i) {
  telemetry::IterationReport r;
  r.campaign = "trailer-demo";
  r.strategy = i < 5 ? "linear" : "observe-adapt";
  r.iteration = i % 5;
  r.channels = {"LEFT_SPINDLE_Z", "RIGHT_SPINDLE_Z", "BODY_PITCH"};
  r.m = {0.5 / (i + 1), 0.25 / (i + 1), 0.8 / (i + 1)};
  r.damage_ratio = {0.7 + 0.05 * i, 1.1, 0.95};
  r.damage_exponent = 5.0;
  r.step = i == 3 ? 0.5 : 1.0;
  r.accepted = i != 3;
  r.note = i == 3 ? "max m_i grew: step halved" : "";
  r.utime_us = 1'700'000'000'000'000 + i;
  return r;
}

rigdrive_lcm::iteration_t decode(const std::vector<std::uint8_t>& bytes) {
  rigdrive_lcm::iteration_t m;
  if (m.decode(bytes.data(), 0, static_cast<int>(bytes.size())) < 0) throw std::runtime_error("does not decode");
  return m;
}

}  // namespace

TEST(IterationPublisher, EveryIterationArrivesInOrderOverMulticast) {
  const std::string failure = test::run_in_private_netns([]() -> std::string {
    telemetry::IterationPublisher publisher(url);  // throws if the self-test fails
    telemetry::LcmSubscriber subscriber(url, telemetry::iteration_channel);
    const int count = 10;
    std::thread receiver([&] {
      for (int tries = 0; tries < 30 && static_cast<int>(subscriber.received().size()) < count; ++tries) subscriber.handle(100);
    });
    for (int i = 0; i < count; ++i) {
      if (!publisher.publish(report(i))) return "publish failed at " + std::to_string(i);
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    receiver.join();
    const auto& got = subscriber.received();
    if (static_cast<int>(got.size()) != count) return "received " + std::to_string(got.size()) + " of " + std::to_string(count);
    for (int i = 0; i < count; ++i) {
      const rigdrive_lcm::iteration_t m = decode(got[static_cast<std::size_t>(i)]);
      const telemetry::IterationReport want = report(i);
      if (m.utime != want.utime_us || m.campaign != want.campaign || m.strategy != want.strategy ||
          m.iteration != want.iteration || m.num_channels != 3 || m.channel != want.channels || m.m != want.m ||
          m.max_m != 0.8 / (i + 1) || m.step != want.step || m.accepted != want.accepted || m.note != want.note ||
          m.damage_ratio != want.damage_ratio || m.damage_exponent != want.damage_exponent) {
        return "iteration message " + std::to_string(i) + " differs from what was published (strategy " + m.strategy +
               ", iteration " + std::to_string(m.iteration) + ")";
      }
    }
    return "";
  });
  EXPECT_EQ(failure, "");
}

TEST(IterationPublisher, ReportOfAnIterateStepCarriesTheResponseChannelNames) {
  control::IterationStep step;
  step.iteration = 4;
  step.response = signal::TimeHistory({{"FL_Z", "m/s^2"}, {"FR_Z", "m/s^2"}}, 204.8, 8);
  step.error_ratio = Eigen::Vector2d(0.12, 0.07);
  step.damage_ratio = Eigen::Vector2d(0.9, 1.3);
  step.damage_exponent = 8.0;
  step.step = 0.5;
  step.accepted = false;
  step.note = "kept the best";
  telemetry::MemoryPublisher memory;
  telemetry::IterationPublisher publisher(memory);
  ASSERT_TRUE(publisher.publish("c1", "linear", step));
  const auto sent = memory.messages_on(telemetry::iteration_channel);
  ASSERT_EQ(sent.size(), 1U);
  const rigdrive_lcm::iteration_t m = decode(sent[0].bytes);
  EXPECT_EQ(m.campaign, "c1");
  EXPECT_EQ(m.strategy, "linear");
  EXPECT_EQ(m.iteration, 4);
  EXPECT_EQ(m.channel, (std::vector<std::string>{"FL_Z", "FR_Z"}));
  EXPECT_EQ(m.m, (std::vector<double>{0.12, 0.07}));
  EXPECT_EQ(m.max_m, 0.12);
  EXPECT_EQ(m.damage_ratio, (std::vector<double>{0.9, 1.3}));
  EXPECT_EQ(m.damage_exponent, 8.0);
  EXPECT_EQ(m.step, 0.5);
  EXPECT_FALSE(m.accepted);
  EXPECT_EQ(m.note, "kept the best");
  EXPECT_GT(m.utime, 1'600'000'000'000'000) << "utime 0 in the report means now";
}

TEST(IterationPublisher, NanMiIsTheMaximumAndBadReportsAreRefused) {
  telemetry::IterationReport r = report(0);
  r.m[1] = std::nan("");
  EXPECT_TRUE(std::isnan(decode(telemetry::encode_iteration(r)).max_m)) << "a silent channel must not hide";
  r = report(0);
  r.m.pop_back();
  EXPECT_THROW(telemetry::encode_iteration(r), std::invalid_argument);
  r = report(0);
  r.damage_ratio.pop_back();
  EXPECT_THROW(telemetry::encode_iteration(r), std::invalid_argument);
  r = report(0);
  r.damage_ratio.clear();
  const auto without = decode(telemetry::encode_iteration(r));
  ASSERT_EQ(without.damage_ratio.size(), 3U);
  EXPECT_TRUE(std::isnan(without.damage_ratio[0])) << "no damage computed shows as NaN, not as a perfect 0";
  r = report(0);
  r.channels.assign(telemetry::max_iteration_channels + 1, "X");
  r.m.assign(telemetry::max_iteration_channels + 1, 0.1);
  EXPECT_THROW(telemetry::encode_iteration(r), std::invalid_argument);
  r = report(0);
  r.channels.assign(telemetry::max_iteration_channels, std::string(95, 'N'));
  r.m.assign(telemetry::max_iteration_channels, 0.1);
  r.damage_ratio.assign(telemetry::max_iteration_channels, 1.0);
  r.note = std::string(1000, 'n');
  EXPECT_LT(telemetry::encode_iteration(r).size(), 65536U) << "the largest allowed message fits LCM's 64 kB";
}
