#include "rigdrive/campaign/noise_sizing.hpp"

#include "rigdrive/campaign/daemon_rig.hpp"
#include "rigdrive/limits/excitation_fit.hpp"
#include "rigdrive/signal/excitation.hpp"

#include <stdexcept>

namespace rigdrive::campaign {

std::optional<rig::RigConfig> daemon_limits(control::Rig& rig) {
  if (auto* d = dynamic_cast<DaemonRig*>(&rig)) return d->limits();
  return std::nullopt;
}

CampaignNoise campaign_noise(signal::ExcitationSpec spec, const ExcitationStep& step,
                             const std::optional<rig::RigConfig>& limits) {
  if (!limits) return {signal::generate_excitation(spec), ""};
  if (spec.names.empty()) {
    for (const auto& a : limits->actuators) spec.names.push_back(a.name);
    if (static_cast<Eigen::Index>(spec.names.size()) != spec.channels) spec.names.clear();
  }
  std::vector<limits::ActuatorLimits> lim;
  {
    std::vector<signal::ChannelInfo> channels;
    for (Eigen::Index c = 0; c < spec.channels; ++c) {
      channels.push_back({spec.names.empty() ? "DRIVE" + std::to_string(c + 1) : spec.names[static_cast<std::size_t>(c)],
                          spec.unit});
    }
    lim = limits::limits_for_drive(channels, *limits);
  }
  if (step.levels_given) {
    try {
      limits::require_excitation_fits(spec, lim, step.limit_share);
    } catch (const std::invalid_argument& e) {
      throw std::runtime_error(std::string("excitation: ") + e.what() +
                               "; lower excitation.end_level, or leave the levels out to have them sized to the limits");
    }
    return {signal::generate_excitation(spec), "noise levels as given fit the actuators' limits"};
  }
  const limits::FittedExcitation fit = limits::fit_excitation(spec, lim, step.limit_share);
  return {signal::generate_excitation(fit.spec), "noise sized to the actuators' limits: " + fit.describe()};
}

}  // namespace rigdrive::campaign
