#pragma once
// A time history: C channels of L samples at one sample rate, each channel with a name and a
// unit. Drives, responses, desired responses and noise excitations are all time histories.
//
// Storage is an L x C column-major Eigen matrix, so every channel is one contiguous column and
// the matrix is the paper's N (l x n) or R (l x m) as it stands: identification, FFTs and the
// RPC III writer all work channel by channel.

#include <Eigen/Core>

#include <string>
#include <vector>

namespace rigdrive::signal {

struct ChannelInfo {
  std::string name;  // e.g. "LF_SPINDLE_Z"
  std::string unit;  // SI or the rig's own, e.g. "m", "m/s^2", "N"
};

class TimeHistory {
 public:
  TimeHistory() = default;
  // Zero-filled history of `samples` samples for the given channels.
  TimeHistory(std::vector<ChannelInfo> channels, double sample_rate_hz, Eigen::Index samples);
  // Takes `data` (samples x channels); its column count must equal channels.size().
  TimeHistory(std::vector<ChannelInfo> channels, double sample_rate_hz, Eigen::MatrixXd data);

  Eigen::Index channels() const { return data_.cols(); }
  Eigen::Index samples() const { return data_.rows(); }
  double sample_rate() const { return sample_rate_hz_; }
  double delta_t() const { return 1.0 / sample_rate_hz_; }
  double duration() const { return static_cast<double>(samples()) / sample_rate_hz_; }
  // How well the rate is known, relative to it: 0 for a rate computed here; a rate read from a
  // file's text (RPC III DELTA_T) is known to one unit in the text's last digit. Compare rates
  // with signal::same_rate (sample_rate.hpp), which honours it.
  double rate_precision() const { return rate_precision_; }
  void set_rate_precision(double relative);
  // Runs the samples at `sample_rate_hz` from now on, known exactly (rate_precision() 0): how a
  // file's 204.80004 Hz becomes the rig's 204.8 once same_rate() says they are one rate.
  void set_sample_rate(double sample_rate_hz);

  const ChannelInfo& info(Eigen::Index channel) const { return channels_.at(channel); }
  ChannelInfo& info(Eigen::Index channel) { return channels_.at(channel); }
  const std::vector<ChannelInfo>& channel_infos() const { return channels_; }
  // Index of the channel with this name, or -1.
  Eigen::Index find_channel(const std::string& name) const;

  // Channel c as a column view (samples long).
  auto channel(Eigen::Index c) { return data_.col(c); }
  auto channel(Eigen::Index c) const { return data_.col(c); }
  double& operator()(Eigen::Index sample, Eigen::Index channel) { return data_(sample, channel); }
  double operator()(Eigen::Index sample, Eigen::Index channel) const { return data_(sample, channel); }

  // The samples x channels matrix.
  Eigen::MatrixXd& data() { return data_; }
  const Eigen::MatrixXd& data() const { return data_; }

  // Samples [first, first + count) of every channel, names and rate kept.
  TimeHistory segment(Eigen::Index first, Eigen::Index count) const;
  // The listed channels, in the order given.
  TimeHistory select_channels(const std::vector<Eigen::Index>& which) const;

 private:
  std::vector<ChannelInfo> channels_;
  double sample_rate_hz_ = 1.0;
  double rate_precision_ = 0.0;
  Eigen::MatrixXd data_;
};

// Default channel names "CH1".."CHn" with the given unit.
std::vector<ChannelInfo> numbered_channels(Eigen::Index count, const std::string& unit = "",
                                           const std::string& prefix = "CH");

}  // namespace rigdrive::signal
