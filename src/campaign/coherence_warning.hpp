#pragma once
// Before a campaign iterates: where inside the control band the noise run's multiple coherence
// is low, the inverse is poor and the iteration diverges there, so the campaign says so, naming
// channel and band, before the first drive plays.

#include "rigdrive/signal/time_history.hpp"
#include "rigdrive/sysid/frf.hpp"

#include <string>
#include <vector>

namespace rigdrive::campaign {

inline constexpr double coherence_warning_threshold = 0.8;  // as `rigdrive sysid` reports

// The noise run's coherence: Welch over `segment` samples (the FRF baseline's), clamped to the
// record.
sysid::FrfEstimate noise_coherence(const signal::TimeHistory& noise_drive, const signal::TimeHistory& noise_response,
                                   Eigen::Index segment);

// One line per band of a response whose multiple coherence is below the threshold within
// [band_low_hz, band_high_hz]; none when clean. `noise_response` names the channels.
std::vector<std::string> coherence_warnings(const sysid::FrfEstimate& coherence, const signal::TimeHistory& noise_response,
                                            double band_low_hz, double band_high_hz,
                                            double threshold = coherence_warning_threshold);

}  // namespace rigdrive::campaign
