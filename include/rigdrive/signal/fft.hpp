#pragma once
// Real FFTs for the whole library, on Eigen's FFT module (KISS FFT backend: header-only, ships
// with libeigen3-dev, any length). Use fast_fft_size() to pad to lengths with small prime factors.

#include <Eigen/Core>

#include <complex>

namespace rigdrive::signal {

// Smallest n' >= n whose only prime factors are 2, 3 and 5.
Eigen::Index fast_fft_size(Eigen::Index n);

// Both refuse nfft < 2 (std::invalid_argument).
// One-sided spectrum (nfft/2 + 1 bins) of x zero-padded (or truncated) to nfft samples.
Eigen::VectorXcd rfft(const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Index nfft);
// Inverse of rfft: nfft real samples from nfft/2 + 1 bins, scaled by 1/nfft.
Eigen::VectorXd irfft(const Eigen::Ref<const Eigen::VectorXcd>& spectrum, Eigen::Index nfft);

}  // namespace rigdrive::signal
