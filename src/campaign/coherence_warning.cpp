#include "coherence_warning.hpp"

#include "rigdrive/sysid/coherence.hpp"

#include <algorithm>
#include <cstdio>

namespace rigdrive::campaign {

sysid::FrfEstimate noise_coherence(const signal::TimeHistory& noise_drive, const signal::TimeHistory& noise_response,
                                   Eigen::Index segment) {
  sysid::FrfOptions o;
  o.segment_length = std::min(segment, noise_drive.samples());
  return sysid::estimate_h1(noise_drive, noise_response, o);
}

std::vector<std::string> coherence_warnings(const sysid::FrfEstimate& frf, const signal::TimeHistory& noise_response,
                                            double band_low_hz, double band_high_hz, double threshold) {
  std::vector<std::string> out;
  for (const auto& b : sysid::low_coherence_bands(frf, threshold, band_low_hz, band_high_hz)) {
    char line[256];
    std::snprintf(line, sizeof line, "coherence of %s below %g at %.4g-%.4g Hz (min %.2f) inside the control band: "
                  "the inverse is poor there and the iteration may diverge",
                  noise_response.info(b.response).name.c_str(), threshold, b.f_low_hz, b.f_high_hz, b.minimum);
    out.emplace_back(line);
  }
  return out;
}

}  // namespace rigdrive::campaign
