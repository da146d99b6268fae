#pragma once
// The classical industry baseline (Cryer et al.; paper: EXISTING METHODS): the H1 frequency
// response estimate H(f) = S_rn(f) S_nn(f)^-1 by Welch averaging, its multiple coherence, and the
// inverse per frequency line by a pseudo-inverse (truncated SVD or Tikhonov), turned into an
// acausal FIR over kmin..kmax so the rest of the system can use either model.

#include "rigdrive/signal/time_history.hpp"
#include "rigdrive/signal/window.hpp"
#include "rigdrive/sysid/inverse_fir.hpp"

#include <Eigen/Core>

#include <vector>

namespace rigdrive::sysid {

enum class FrfInversion {
  TruncatedSvd,  // singular values below svd_relative_tolerance * sigma_max are dropped
  Tikhonov,      // (H^H H + lambda sigma_max^2 I)^-1 H^H
};

struct FrfOptions {
  Eigen::Index segment_length = 1024;  // samples per Welch segment: the frequency resolution
  double overlap = 0.5;                // [0, 1)
  signal::WindowKind window = signal::WindowKind::Hann;
  FrfInversion inversion = FrfInversion::TruncatedSvd;
  double svd_relative_tolerance = 1e-3;
  double tikhonov_lambda = 1e-3;
  int kmin = -256;  // lags of the FIR taken from the inverse's circular impulse response;
  int kmax = 255;   // kmax - kmin + 1 must not exceed segment_length
};

struct FrfEstimate {
  Eigen::VectorXd frequency_hz;       // segment_length / 2 + 1 lines
  std::vector<Eigen::MatrixXcd> h1;   // per line: responses x drives
  Eigen::MatrixXd coherence;          // lines x responses: multiple coherence of each response
  // Per response j: lines x drives, the ordinary coherence |S_rn|^2 / (S_nn S_rr) of response j
  // with each drive alone (scipy.signal.coherence); with one drive it is the multiple coherence.
  std::vector<Eigen::MatrixXd> ordinary_coherence;
  Eigen::Index segments = 0;
};

// Throws std::invalid_argument on mismatched lengths/rates, too short a record, bad options.
FrfEstimate estimate_h1(const signal::TimeHistory& drive, const signal::TimeHistory& response, const FrfOptions& o);
// Per line: drives x responses.
std::vector<Eigen::MatrixXcd> invert_frf(const FrfEstimate& frf, const FrfOptions& o);
// H1, inverted, to the FIR taps Hinv(kmin..kmax) (lag k read at k mod segment_length).
InverseFir frf_inverse_fir(const signal::TimeHistory& drive, const signal::TimeHistory& response, const FrfOptions& o);

}  // namespace rigdrive::sysid
