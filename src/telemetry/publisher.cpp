#include "rigdrive/telemetry/publisher.hpp"

#include <lcm/lcm.h>
#include <unistd.h>

#include <chrono>
#include <stdexcept>

namespace rigdrive::telemetry {

bool MemoryPublisher::publish(std::string_view channel, std::span<const std::uint8_t> bytes) {
  std::lock_guard<std::mutex> lock(mutex_);
  messages_.push_back({std::string(channel), std::vector<std::uint8_t>(bytes.begin(), bytes.end())});
  return true;
}

std::vector<PublishedMessage> MemoryPublisher::messages() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return messages_;
}

std::vector<PublishedMessage> MemoryPublisher::messages_on(std::string_view channel) const {
  std::lock_guard<std::mutex> lock(mutex_);
  std::vector<PublishedMessage> out;
  for (const auto& m : messages_) {
    if (m.channel == channel) out.push_back(m);
  }
  return out;
}

std::string multicast_help(const std::string& url) {
  return "LCM self-test failed on " + url +
         ": a message published to the multicast group did not come back. Multicast is probably not "
         "routed. On one machine, route it over loopback:\n"
         "  sudo ip link set lo multicast on\n"
         "  sudo ip route add 224.0.0.0/4 dev lo\n"
         "(on a network, route 224.0.0.0/4 to the interface the telemetry clients are on, and keep ttl=0 "
         "or 1 in the URL).";
}

namespace {
struct SelfTest {
  bool received = false;
};
void on_self_test(const lcm_recv_buf_t*, const char*, void* user) { static_cast<SelfTest*>(user)->received = true; }
}  // namespace

LcmPublisher::LcmPublisher(const std::string& url, int self_test_timeout_ms) : url_(url) {
  lcm_t* lcm = lcm_create(url.c_str());
  if (lcm == nullptr) {
    throw std::runtime_error("LCM: cannot open " + url + " (bad URL, or the multicast socket cannot be bound). " +
                             multicast_help(url));
  }
  lcm_ = lcm;
  // Forced self-test (as Drake's DrakeLcm does): a bad network setup fails now, not silently later.
  SelfTest result;
  const std::string channel = "RIGDRIVE_SELF_TEST_" + std::to_string(::getpid());
  lcm_subscription_t* sub = lcm_subscribe(lcm, channel.c_str(), on_self_test, &result);
  const std::uint8_t ping[4] = {'p', 'i', 'n', 'g'};
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::milliseconds(self_test_timeout_ms);
  while (!result.received && std::chrono::steady_clock::now() < give_up) {
    lcm_publish(lcm, channel.c_str(), ping, sizeof ping);
    lcm_handle_timeout(lcm, 100);
  }
  lcm_unsubscribe(lcm, sub);
  if (!result.received) {
    lcm_destroy(lcm);
    lcm_ = nullptr;
    throw std::runtime_error(multicast_help(url));
  }
}

LcmPublisher::~LcmPublisher() {
  if (lcm_ != nullptr) lcm_destroy(static_cast<lcm_t*>(lcm_));
}

bool LcmPublisher::publish(std::string_view channel, std::span<const std::uint8_t> bytes) {
  const std::string name(channel);
  return lcm_publish(static_cast<lcm_t*>(lcm_), name.c_str(), bytes.data(), static_cast<unsigned>(bytes.size())) == 0;
}

namespace {
void on_message(const lcm_recv_buf_t* rbuf, const char*, void* user) {
  auto* out = static_cast<std::vector<std::vector<std::uint8_t>>*>(user);
  const auto* p = static_cast<const std::uint8_t*>(rbuf->data);
  out->emplace_back(p, p + rbuf->data_size);
}
}  // namespace

LcmSubscriber::LcmSubscriber(const std::string& url, const std::string& channel) {
  lcm_t* lcm = lcm_create(url.c_str());
  if (lcm == nullptr) throw std::runtime_error("LCM: cannot open " + url + ". " + multicast_help(url));
  lcm_ = lcm;
  subscription_ = lcm_subscribe(lcm, channel.c_str(), on_message, &received_);
}

LcmSubscriber::~LcmSubscriber() {
  if (lcm_ != nullptr) {
    lcm_unsubscribe(static_cast<lcm_t*>(lcm_), static_cast<lcm_subscription_t*>(subscription_));
    lcm_destroy(static_cast<lcm_t*>(lcm_));
  }
}

int LcmSubscriber::handle(int timeout_ms) {
  const std::size_t before = received_.size();
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
  for (;;) {
    const auto left_us = std::chrono::duration_cast<std::chrono::microseconds>(give_up - std::chrono::steady_clock::now());
    if (left_us.count() <= 0) break;
    const auto left = std::chrono::milliseconds((left_us.count() + 999) / 1000);  // round up: never 0 early
    if (lcm_handle_timeout(static_cast<lcm_t*>(lcm_), static_cast<int>(left.count())) <= 0) break;
  }
  return static_cast<int>(received_.size() - before);
}

}  // namespace rigdrive::telemetry
