#pragma once
// A campaign's generated noise, sized to the actuators it plays on when their limits are known:
// the default levels (the paper's +-5 mm rising to +-25 mm) ask a real rig for more velocity and
// acceleration than it has, and the campaign stopped at its first play. Levels given in the
// campaign file are kept and must fit; a refusal comes before any play and names the level
// that would.

#include "rigdrive/campaign/campaign_spec.hpp"
#include "rigdrive/control/rig.hpp"
#include "rigdrive/rig/rig_config.hpp"
#include "rigdrive/signal/time_history.hpp"

#include <optional>
#include <string>

namespace rigdrive::campaign {

struct CampaignNoise {
  signal::TimeHistory noise;
  std::string note;  // what was done about the limits, for the progress log ("" without limits)
};

// `spec` is the campaign's excitation with the rig's channels and rate filled in. Throws
// std::runtime_error when given levels do not fit `limits`.
CampaignNoise campaign_noise(signal::ExcitationSpec spec, const ExcitationStep& step,
                             const std::optional<rig::RigConfig>& limits);

// The limits of the rig when it is rigdrived (campaign/daemon_rig.hpp), asked over its socket;
// nullopt for any other rig.
std::optional<rig::RigConfig> daemon_limits(control::Rig& rig);

}  // namespace rigdrive::campaign
