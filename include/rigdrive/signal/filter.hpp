#pragma once
// Zero-phase band-pass and resampling in the frequency domain, on whole records. Drive
// corrections are band-limited this way so an iteration cannot walk the actuators away at
// frequencies the responses say nothing about (accelerations near 0 Hz), nor push energy above
// the control band.

#include "rigdrive/signal/time_history.hpp"

#include <Eigen/Core>

namespace rigdrive::signal {

struct BandPass {
  double f_low_hz = 0.0;    // 0: no high-pass
  double f_high_hz = 0.0;   // 0: no low-pass
  double transition_hz = 0.5;  // width of the raised-cosine edges
};

// Zero-phase band-pass of every column: the record is padded (mirror) and its spectrum
// multiplied by a gain that is 1 inside [f_low, f_high], 0 outside, with raised-cosine edges.
// An empty record comes back empty; a record of 1 sample is refused (std::invalid_argument).
Eigen::MatrixXd band_pass(const Eigen::Ref<const Eigen::MatrixXd>& samples_by_channel, double sample_rate_hz,
                          const BandPass& band);

// The gain band_pass applies at frequency f.
double band_pass_gain(const BandPass& band, double f_hz);

// Fourier resampling of a whole record to a new rate (scipy.signal.resample): new length
// round(L * new_rate / old_rate). Meant for periodic or tapered records such as targets.
TimeHistory resample(const TimeHistory& th, double new_rate_hz);

}  // namespace rigdrive::signal
