#pragma once
// Noise sized to the rig it plays on. The default noise of the paper (+-25 mm at 0.5-50 Hz) asks a
// real rig for more velocity or acceleration than it has, and the first play is refused. The
// noise is linear in its levels (signal/excitation.hpp: the envelope multiplies one unit-RMS
// record per channel), so the largest noise of a given shape, band, duration and seed within a
// share of every actuator's stroke, velocity and acceleration is that noise with both levels
// scaled by share / (its worst limit use).

#include "rigdrive/limits/actuator_limits.hpp"
#include "rigdrive/signal/excitation.hpp"

#include <string>
#include <vector>

namespace rigdrive::limits {

struct FittedExcitation {
  signal::ExcitationSpec spec;  // the levels scaled; everything else as given
  double scale = 1.0;           // applied to start_level and end_level
  double share = 0.8;           // of the binding limit the fitted noise uses
  std::string binding;          // "velocity of LEFT_Z (max_velocity_m_s 1)"
  std::string describe() const; // "+-5.1 mm rising to +-19.2 mm: 80 % of the velocity of LEFT_Z ..."
};

// The noise of `spec` with its levels scaled so that its most-used limit is used `share`
// (0 < share <= 1). `limits` has one entry per channel of the noise (limits_for_drive).
FittedExcitation fit_excitation(const signal::ExcitationSpec& spec, const std::vector<ActuatorLimits>& limits,
                                double share = 0.8);

// Throws std::invalid_argument when the noise of `spec` as given exceeds a limit, naming the
// limit, what the noise asks of it, and the end level that fits within `share` of the limits.
void require_excitation_fits(const signal::ExcitationSpec& spec, const std::vector<ActuatorLimits>& limits,
                             double share = 0.8);

}  // namespace rigdrive::limits
