#pragma once
// Where the noise run cannot be trusted: the frequency bands where a response's multiple
// coherence with the drives (FrfEstimate, Welch over the FRF baseline's segments) falls below a
// threshold. There the response is not a linear function of the drives (noise, nonlinearity,
// a drive that did not excite the band), the inverse is poor and an iteration diverges.

#include "rigdrive/sysid/frf.hpp"

#include <vector>

namespace rigdrive::sysid {

struct CoherenceBand {
  Eigen::Index response = 0;          // response channel
  double f_low_hz = 0.0, f_high_hz = 0.0;  // first and last spectral line of the run
  double minimum = 0.0;               // lowest multiple coherence in the run
};

// Runs of consecutive lines in [f_min_hz, f_max_hz] with multiple coherence below threshold,
// response by response, lowest frequency first. Throws on a threshold outside (0, 1] or an
// empty band.
std::vector<CoherenceBand> low_coherence_bands(const FrfEstimate& frf, double threshold, double f_min_hz,
                                               double f_max_hz);

}  // namespace rigdrive::sysid
