#pragma once
// Welch power spectral density: the one-sided PSD of each channel, averaged over windowed,
// overlapping segments (scipy.signal.welch with detrend=False, scaling='density').

#include "rigdrive/signal/time_history.hpp"
#include "rigdrive/signal/window.hpp"

#include <Eigen/Core>

namespace rigdrive::signal {

struct WelchOptions {
  Eigen::Index segment_length = 1024;  // samples per segment (nperseg)
  double overlap = 0.5;                // fraction of a segment shared with the next, [0, 1)
  WindowKind window = WindowKind::Hann;
};

struct Spectrum {
  Eigen::VectorXd frequency_hz;  // segment_length/2 + 1 lines, 0 .. fs/2
  Eigen::MatrixXd psd;           // lines x channels, [unit^2/Hz]
};

// Segment length is clamped to the record length. Throws on an empty record or bad overlap.
Spectrum welch_psd(const Eigen::Ref<const Eigen::MatrixXd>& samples_by_channel, double sample_rate_hz,
                   const WelchOptions& options = {});
Spectrum welch_psd(const TimeHistory& th, const WelchOptions& options = {});

}  // namespace rigdrive::signal
