#pragma once
// Windows for spectral estimation and tapers for the ends of drives.

#include <Eigen/Core>

#include <string>

namespace rigdrive::signal {

enum class WindowKind { Rectangular, Hann, Hamming };

// Periodic ("DFT-even") window of n points, as scipy.signal.get_window makes for spectra.
Eigen::VectorXd make_window(WindowKind kind, Eigen::Index n);
WindowKind parse_window(const std::string& name);  // "hann", "hamming", "rect"/"boxcar"

// Multiplies the first and last `taper_samples` of every channel by a raised-cosine ramp
// (0 at the ends, 1 inside), so a drive starts and stops at rest without a step.
void apply_end_tapers(Eigen::Ref<Eigen::MatrixXd> samples_by_channel, Eigen::Index taper_samples);

}  // namespace rigdrive::signal
