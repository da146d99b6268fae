#pragma once
// A campaign's actuator limits and what its [limits] policy makes of a drive beyond them. The
// limits are those [limits] rig_config names, else those rigdrived says of its own actuators,
// else unknown: then drives play as computed and only the rig checks them.

#include "progress.hpp"

#include "rigdrive/campaign/campaign.hpp"
#include "rigdrive/rig/rig_config.hpp"
#include "rigdrive/limits/actuator_limits.hpp"
#include "rigdrive/limits/drive_solve.hpp"
#include "rigdrive/limits/forward_model.hpp"

#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace rigdrive::campaign {

class DriveLimits {
 public:
  // `rig` is the campaign's rig as given (a DaemonRig is asked for its limits).
  DriveLimits(const LimitsStep& step, control::Rig& rig, const CampaignHooks& hooks);

  const std::optional<rig::RigConfig>& rig_limits() const { return rig_; }
  // The policy solves drives within the limits: the forward model must be identified.
  bool solves() const { return rig_ && policy_ == LimitPolicy::optimize; }

  // Why `drive` must not play (the limits, then the campaign's own check), or nullopt.
  std::optional<std::string> refusal(const signal::TimeHistory& drive) const;

  // What the policy makes of an iteration's drive (IterationOptions::limit_drive), for drives with
  // `channels`; `forward` is needed when solves(). Empty when the limits are unknown or the
  // policy is refuse. A drive the solve cannot bring within the limits throws DriveRefused.
  std::function<signal::TimeHistory(const signal::TimeHistory&)> policy(const std::vector<signal::ChannelInfo>& channels,
                                                                        const limits::ForwardModel* forward,
                                                                        const limits::DriveSolveOptions& solve,
                                                                        Progress& progress) const;

  // The policy in words, for the progress line of each strategy.
  std::string describe() const;

 private:
  LimitPolicy policy_;
  std::optional<rig::RigConfig> rig_;
  std::function<std::optional<std::string>(const signal::TimeHistory&)> check_;
};

}  // namespace rigdrive::campaign
