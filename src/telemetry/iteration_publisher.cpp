#include "rigdrive/telemetry/iteration_publisher.hpp"

#include "rigdrive/control/iteration.hpp"

#include <rigdrive_lcm/iteration_t.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

namespace rigdrive::telemetry {
namespace {

constexpr std::size_t max_text = 1000;

void check_text(const std::string& what, const std::string& text) {
  if (text.size() > max_text) {
    throw std::invalid_argument("iteration_t: " + what + " has " + std::to_string(text.size()) + " characters, at most " +
                                std::to_string(max_text));
  }
}

std::int64_t wall_utime_now() {
  return std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::system_clock::now().time_since_epoch()).count();
}

}  // namespace

IterationReport iteration_report(std::string campaign, std::string strategy, const control::IterationStep& step) {
  IterationReport r;
  r.campaign = std::move(campaign);
  r.strategy = std::move(strategy);
  r.iteration = step.iteration;
  for (Eigen::Index c = 0; c < step.error_ratio.size(); ++c) {
    r.channels.push_back(c < step.response.channels() ? step.response.info(c).name : "CH" + std::to_string(c + 1));
    r.m.push_back(step.error_ratio[c]);
  }
  r.damage_ratio.assign(step.damage_ratio.data(), step.damage_ratio.data() + step.damage_ratio.size());
  r.damage_exponent = step.damage_exponent;
  r.step = step.step;
  r.accepted = step.accepted;
  r.note = step.note;
  return r;
}

std::vector<std::uint8_t> encode_iteration(const IterationReport& report) {
  if (report.channels.size() != report.m.size()) {
    throw std::invalid_argument("iteration_t: " + std::to_string(report.channels.size()) + " channel names for " +
                                std::to_string(report.m.size()) + " m_i values");
  }
  if (!report.damage_ratio.empty() && report.damage_ratio.size() != report.m.size()) {
    throw std::invalid_argument("iteration_t: " + std::to_string(report.damage_ratio.size()) + " damage ratios for " +
                                std::to_string(report.m.size()) + " m_i values");
  }
  if (report.m.size() > max_iteration_channels) {
    throw std::invalid_argument("iteration_t: " + std::to_string(report.m.size()) + " channels, at most " +
                                std::to_string(max_iteration_channels));
  }
  check_text("campaign", report.campaign);
  check_text("strategy", report.strategy);
  check_text("note", report.note);
  for (const auto& c : report.channels) check_text("channel name", c);
  rigdrive_lcm::iteration_t msg;
  msg.utime = report.utime_us != 0 ? report.utime_us : wall_utime_now();
  msg.campaign = report.campaign;
  msg.strategy = report.strategy;
  msg.iteration = report.iteration;
  msg.num_channels = static_cast<std::int16_t>(report.m.size());
  msg.channel = report.channels;
  msg.m = report.m;
  // A NaN m_i (a silent channel) must show as the worst, not vanish from the maximum.
  msg.max_m = 0.0;
  for (double v : report.m) msg.max_m = std::isnan(v) || std::isnan(msg.max_m) ? std::nan("") : std::max(msg.max_m, v);
  msg.step = report.step;
  msg.accepted = report.accepted;
  msg.note = report.note;
  msg.damage_ratio = report.damage_ratio.empty() ? std::vector<double>(report.m.size(), std::nan("")) : report.damage_ratio;
  msg.damage_exponent = report.damage_exponent;
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(msg.getEncodedSize()));
  if (msg.encode(bytes.data(), 0, static_cast<int>(bytes.size())) < 0) throw std::runtime_error("iteration_t: encoding failed");
  return bytes;
}

IterationPublisher::IterationPublisher(const std::string& url)
    : owned_(std::make_unique<LcmPublisher>(url)), publisher_(owned_.get()) {}

IterationPublisher::IterationPublisher(Publisher& publisher) : publisher_(&publisher) {}

IterationPublisher::~IterationPublisher() = default;

bool IterationPublisher::publish(const IterationReport& report) {
  const std::vector<std::uint8_t> bytes = encode_iteration(report);
  if (publisher_->publish(iteration_channel, bytes)) return true;
  ++failures_;
  return false;
}

bool IterationPublisher::publish(std::string_view campaign, std::string_view strategy, const control::IterationStep& step) {
  return publish(iteration_report(std::string(campaign), std::string(strategy), step));
}

}  // namespace rigdrive::telemetry
