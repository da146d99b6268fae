#pragma once
// The real rig, through rigdrived: each play sends the drive over the control socket, the daemon
// checks it against the actuator limits before arming (a refusal throws control::DriveRefused and
// nothing moves), plays it in real time over CAN and returns the recorded play window.

#include "rigdrive/control/rig.hpp"
#include "rigdrive/rig/rig_config.hpp"

#include <functional>
#include <optional>
#include <string>

namespace rigdrive::campaign {

class DaemonRig final : public control::Rig {
 public:
  // `drive_channels` and `response_channels` are learned from the daemon's status line.
  explicit DaemonRig(std::string socket_path);
  signal::TimeHistory play(const signal::TimeHistory& drive) override;
  Eigen::Index drive_channels() const override { return drive_channels_; }
  Eigen::Index response_channels() const override { return response_channels_; }
  double sample_rate() const override { return sample_rate_; }
  std::string describe() const override;
  // Called with (sample, samples) while a drive plays.
  std::function<void(long long, long long)> on_progress;
  // The limits the daemon checks every drive against (its `limits` request), or nullopt from a
  // rigdrived too old to say them.
  std::optional<rig::RigConfig> limits() const;

 private:
  std::string socket_;
  Eigen::Index drive_channels_ = 0, response_channels_ = 0;
  double sample_rate_ = 0.0;
  std::string status_;
};

}  // namespace rigdrive::campaign
