#pragma once
// Telemetry behind a small interface (after Drake's DrakeLcmInterface): publish encoded messages
// on named channels. Two implementations: LcmPublisher (real LCM, UDP multicast) and
// MemoryPublisher (keeps what was published, for tests and for machines without a network).
//
// Not RT-safe: LCM's publish can block on the socket. Only the daemon's telemetry thread calls
// publish(); the RT loop hands its records to that thread through a lock-free hand-off.

#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace rigdrive::telemetry {

inline constexpr const char* default_lcm_url = "udpm://239.255.76.67:7667?ttl=0";
inline constexpr const char* sample_channel = "RIGDRIVE_SAMPLE";
inline constexpr const char* status_channel = "RIGDRIVE_STATUS";
inline constexpr const char* fault_channel = "RIGDRIVE_FAULT";
inline constexpr const char* warning_channel = "RIGDRIVE_WARNING";

class Publisher {
 public:
  virtual ~Publisher() = default;
  Publisher() = default;
  Publisher(const Publisher&) = delete;
  Publisher& operator=(const Publisher&) = delete;
  // Returns false when the message could not be sent (counted by the caller).
  virtual bool publish(std::string_view channel, std::span<const std::uint8_t> bytes) = 0;
};

struct PublishedMessage {
  std::string channel;
  std::vector<std::uint8_t> bytes;
};

class MemoryPublisher final : public Publisher {
 public:
  bool publish(std::string_view channel, std::span<const std::uint8_t> bytes) override;
  std::vector<PublishedMessage> messages() const;
  std::vector<PublishedMessage> messages_on(std::string_view channel) const;

 private:
  mutable std::mutex mutex_;
  std::vector<PublishedMessage> messages_;
};

class LcmPublisher final : public Publisher {
 public:
  // Opens LCM on `url` and runs the self-test: a message published on a private channel must
  // come back within `self_test_timeout_ms`. Throws std::runtime_error otherwise, with the
  // commands that set up multicast on the loopback interface.
  explicit LcmPublisher(const std::string& url = default_lcm_url, int self_test_timeout_ms = 1000);
  ~LcmPublisher() override;
  bool publish(std::string_view channel, std::span<const std::uint8_t> bytes) override;
  const std::string& url() const { return url_; }

 private:
  std::string url_;
  void* lcm_ = nullptr;  // lcm_t*
};

// A subscriber for tests and tools: receives raw messages of one channel over LCM.
class LcmSubscriber {
 public:
  LcmSubscriber(const std::string& url, const std::string& channel);
  ~LcmSubscriber();
  LcmSubscriber(const LcmSubscriber&) = delete;
  LcmSubscriber& operator=(const LcmSubscriber&) = delete;
  // Handles incoming messages for up to `timeout_ms`; returns how many arrived.
  int handle(int timeout_ms);
  std::vector<std::vector<std::uint8_t>>& received() { return received_; }

 private:
  void* lcm_ = nullptr;
  void* subscription_ = nullptr;
  std::vector<std::vector<std::uint8_t>> received_;
};

// The message a failed multicast self-test gives: what is wrong and the commands that fix it.
std::string multicast_help(const std::string& url);

}  // namespace rigdrive::telemetry
