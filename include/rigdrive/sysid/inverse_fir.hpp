#pragma once
// The linear inverse model of the rig: an acausal MIMO FIR filter Hinv(k), k = kmin..kmax, that
// maps m response channels to n drive channels (paper eq. 11):
//
//     c(k) = sum_{i = kmin}^{kmax} Hinv(i) a(k - i),     a(k) = 0 outside the record.
//
// kmin < 0 is the acausal part: the drive at k depends on the response up to -kmin samples later,
// which is what a mixed-phase rig needs for a stable inverse.

#include "rigdrive/signal/time_history.hpp"

#include <Eigen/Core>

#include <vector>

namespace rigdrive::sysid {

class InverseFir {
 public:
  InverseFir() = default;
  // `taps[i - kmin]` is Hinv(i), drives x responses; all taps must have the same shape.
  InverseFir(int kmin, std::vector<Eigen::MatrixXd> taps, double sample_rate_hz);

  int kmin() const { return kmin_; }
  int kmax() const { return kmin_ + static_cast<int>(taps_.size()) - 1; }
  int taps() const { return static_cast<int>(taps_.size()); }  // r = kmax - kmin + 1
  Eigen::Index drives() const { return taps_.empty() ? 0 : taps_.front().rows(); }      // n
  Eigen::Index responses() const { return taps_.empty() ? 0 : taps_.front().cols(); }   // m
  double sample_rate() const { return sample_rate_hz_; }

  // Hinv(lag), drives x responses, in drive unit per response unit. Throws outside kmin..kmax.
  const Eigen::MatrixXd& tap(int lag) const;
  // The impulse response h_cj(kmin..kmax) from response channel j to drive channel c.
  Eigen::VectorXd impulse_response(Eigen::Index drive, Eigen::Index response) const;

  // c = Hinv * a with zero padding, as the paper: the drive for `response` (same length and
  // rate; its channel count must be m). Computed by FFT, O(L log L) per channel pair. The drive
  // channels carry drive_channels() names when they are set, else CH1..CHn.
  signal::TimeHistory apply(const signal::TimeHistory& response) const;
  // The same on a bare samples x m matrix.
  Eigen::MatrixXd apply(const Eigen::Ref<const Eigen::MatrixXd>& response_samples) const;

  // Channel descriptions carried along for files and reports (optional, may be empty).
  std::vector<signal::ChannelInfo>& drive_channels() { return drive_channels_; }
  const std::vector<signal::ChannelInfo>& drive_channels() const { return drive_channels_; }
  std::vector<signal::ChannelInfo>& response_channels() { return response_channels_; }
  const std::vector<signal::ChannelInfo>& response_channels() const { return response_channels_; }

  // The RMS values the identification normalized each channel by (1 when unknown): Hinv in
  // normalized units is drive_scale^-1 Hinv(k) response_scale, and gamma acts on that one.
  Eigen::VectorXd& drive_scale() { return drive_scale_; }
  const Eigen::VectorXd& drive_scale() const { return drive_scale_; }
  Eigen::VectorXd& response_scale() { return response_scale_; }
  const Eigen::VectorXd& response_scale() const { return response_scale_; }

 private:
  int kmin_ = 0;
  std::vector<Eigen::MatrixXd> taps_;
  double sample_rate_hz_ = 1.0;
  std::vector<signal::ChannelInfo> drive_channels_;
  std::vector<signal::ChannelInfo> response_channels_;
  Eigen::VectorXd drive_scale_;
  Eigen::VectorXd response_scale_;
};

}  // namespace rigdrive::sysid
