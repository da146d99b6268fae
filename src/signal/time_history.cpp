#include "rigdrive/signal/time_history.hpp"

#include <stdexcept>
#include <utility>

namespace rigdrive::signal {

namespace {
void check_rate(double sample_rate_hz) {
  if (!(sample_rate_hz > 0.0) || sample_rate_hz > 1e9) {
    throw std::invalid_argument("time history: sample rate must be positive and finite, got " +
                                std::to_string(sample_rate_hz) + " Hz");
  }
}
}  // namespace

TimeHistory::TimeHistory(std::vector<ChannelInfo> channels, double sample_rate_hz, Eigen::Index samples)
    : channels_(std::move(channels)), sample_rate_hz_(sample_rate_hz),
      data_(Eigen::MatrixXd::Zero(samples, static_cast<Eigen::Index>(channels_.size()))) {
  check_rate(sample_rate_hz);
}

TimeHistory::TimeHistory(std::vector<ChannelInfo> channels, double sample_rate_hz, Eigen::MatrixXd data)
    : channels_(std::move(channels)), sample_rate_hz_(sample_rate_hz), data_(std::move(data)) {
  check_rate(sample_rate_hz);
  if (data_.cols() != static_cast<Eigen::Index>(channels_.size())) {
    throw std::invalid_argument("time history: " + std::to_string(channels_.size()) +
                                " channel descriptions for a matrix of " + std::to_string(data_.cols()) +
                                " columns");
  }
}

void TimeHistory::set_rate_precision(double relative) {
  if (!(relative >= 0.0) || !(relative < 1.0)) {
    throw std::invalid_argument("time history: rate precision must be in [0, 1), got " + std::to_string(relative));
  }
  rate_precision_ = relative;
}

void TimeHistory::set_sample_rate(double sample_rate_hz) {
  check_rate(sample_rate_hz);
  sample_rate_hz_ = sample_rate_hz;
  rate_precision_ = 0.0;
}

Eigen::Index TimeHistory::find_channel(const std::string& name) const {
  for (std::size_t i = 0; i < channels_.size(); ++i) {
    if (channels_[i].name == name) return static_cast<Eigen::Index>(i);
  }
  return -1;
}

TimeHistory TimeHistory::segment(Eigen::Index first, Eigen::Index count) const {
  if (first < 0 || count < 0 || first + count > samples()) {
    throw std::out_of_range("time history: segment [" + std::to_string(first) + ", " +
                            std::to_string(first + count) + ") outside 0.." + std::to_string(samples()));
  }
  TimeHistory out(channels_, sample_rate_hz_, Eigen::MatrixXd(data_.middleRows(first, count)));
  out.rate_precision_ = rate_precision_;
  return out;
}

TimeHistory TimeHistory::select_channels(const std::vector<Eigen::Index>& which) const {
  std::vector<ChannelInfo> infos;
  Eigen::MatrixXd picked(samples(), static_cast<Eigen::Index>(which.size()));
  for (std::size_t k = 0; k < which.size(); ++k) {
    const Eigen::Index c = which[k];
    if (c < 0 || c >= channels()) {
      throw std::out_of_range("time history: no channel " + std::to_string(c + 1) + " (have " +
                              std::to_string(channels()) + ")");
    }
    infos.push_back(channels_[static_cast<std::size_t>(c)]);
    picked.col(static_cast<Eigen::Index>(k)) = data_.col(c);
  }
  TimeHistory out(std::move(infos), sample_rate_hz_, std::move(picked));
  out.rate_precision_ = rate_precision_;
  return out;
}

std::vector<ChannelInfo> numbered_channels(Eigen::Index count, const std::string& unit, const std::string& prefix) {
  std::vector<ChannelInfo> out;
  for (Eigen::Index i = 0; i < count; ++i) out.push_back({prefix + std::to_string(i + 1), unit});
  return out;
}

}  // namespace rigdrive::signal
