#pragma once
// Campaign iterations on LCM: after each play, the m_i table (per response channel RMS error
// ratio, Brudnak 2005), the step and whether the drive was kept, as rigdrive_lcm::iteration_t on
// channel RIGDRIVE_ITERATION, so lcm-spy or a plotting tool follows a campaign live.
//
// Not RT: called by campaign code between plays (LCM's publish may block on the socket).

#include "rigdrive/telemetry/publisher.hpp"

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace rigdrive::control {
struct IterationStep;
}

namespace rigdrive::telemetry {

inline constexpr const char* iteration_channel = "RIGDRIVE_ITERATION";
inline constexpr std::size_t max_iteration_channels = 256;  // keeps a message under 64 kB

struct IterationReport {
  std::string campaign;
  std::string strategy;
  int iteration = 0;                  // 0: the first drive
  std::vector<std::string> channels;  // response channel names
  std::vector<double> m;              // m_i per channel, same order
  std::vector<double> damage_ratio;   // pseudo-damage ratio per channel; empty: NaN for each
  double damage_exponent = 0.0;       // its Basquin exponent b
  double step = 1.0;
  bool accepted = true;
  std::string note;
  std::int64_t utime_us = 0;          // 0: the wall clock at encoding
};

// The report of one control::iterate() step: channel names from its response.
IterationReport iteration_report(std::string campaign, std::string strategy, const control::IterationStep& step);

// The encoded iteration_t. Throws std::invalid_argument when channels and m (or a non-empty
// damage_ratio) differ in length,
// there are more than max_iteration_channels, or a text is longer than 1000 characters.
std::vector<std::uint8_t> encode_iteration(const IterationReport& report);

class IterationPublisher {
 public:
  // LCM on `url` with the publisher's multicast self-test; throws std::runtime_error saying how to
  // set multicast up when it fails.
  explicit IterationPublisher(const std::string& url);
  // Any publisher (a MemoryPublisher in tests, the daemon's own); it must outlive this object.
  explicit IterationPublisher(Publisher& publisher);
  ~IterationPublisher();
  IterationPublisher(const IterationPublisher&) = delete;
  IterationPublisher& operator=(const IterationPublisher&) = delete;

  // False when LCM could not send it (counted in failures()); throws like encode_iteration.
  bool publish(const IterationReport& report);
  bool publish(std::string_view campaign, std::string_view strategy, const control::IterationStep& step);
  std::uint64_t failures() const { return failures_; }

 private:
  std::unique_ptr<Publisher> owned_;
  Publisher* publisher_ = nullptr;
  std::uint64_t failures_ = 0;
};

}  // namespace rigdrive::telemetry
