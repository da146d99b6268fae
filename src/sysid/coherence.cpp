#include "rigdrive/sysid/coherence.hpp"

#include <algorithm>
#include <stdexcept>

namespace rigdrive::sysid {

std::vector<CoherenceBand> low_coherence_bands(const FrfEstimate& frf, double threshold, double f_min_hz,
                                               double f_max_hz) {
  if (!(threshold > 0.0 && threshold <= 1.0)) throw std::invalid_argument("coherence threshold must lie in (0, 1]");
  if (!(f_max_hz >= f_min_hz)) throw std::invalid_argument("coherence band: upper edge below the lower one");
  std::vector<CoherenceBand> out;
  const Eigen::Index lines = frf.frequency_hz.size();
  for (Eigen::Index j = 0; j < frf.coherence.cols(); ++j) {
    bool open = false;
    for (Eigen::Index f = 0; f < lines; ++f) {
      const double hz = frf.frequency_hz[f];
      const bool low = hz >= f_min_hz && hz <= f_max_hz && frf.coherence(f, j) < threshold;
      if (low && !open) {
        out.push_back({j, hz, hz, frf.coherence(f, j)});
        open = true;
      } else if (low) {
        out.back().f_high_hz = hz;
        out.back().minimum = std::min(out.back().minimum, frf.coherence(f, j));
      } else {
        open = false;
      }
    }
  }
  return out;
}

}  // namespace rigdrive::sysid
