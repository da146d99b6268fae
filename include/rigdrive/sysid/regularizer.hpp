#pragma once
// The preferences of regularized least squares (paper eq. 16-19), as the r x r matrix Q0 over the
// lags kmin..kmax of one impulse response. The full penalty is Q = I_n kron I_m kron Q0: the same
// preference on every response-to-drive path, which is what keeps eq. (17) one Cholesky
// factorization with n right-hand sides.

#include <Eigen/Core>

#include <string>

namespace rigdrive::sysid {

enum class RegularizerKind {
  None,       // plain least squares, eq. (13)
  Ridge,      // Q0 = I: minimum-norm preference
  TimeDecay,  // Q_k: taps scaled by the envelope exp(-|k| / k_c), eq. (18)
  Band,       // Q_theta: energy outside f_low..f_up penalized, eq. (19)
  Combined,   // a Q_k + b Q_theta
};

struct Regularizer {
  RegularizerKind kind = RegularizerKind::None;
  // Time decay: |h(k_s)| = mu |h(0)| gives k_c = k_s / ln(1/mu) (paper: mu = 0.1, k_s = 400).
  // A positive time_constant_kc is used as k_c directly and mu, k_s are ignored.
  double mu = 0.1;
  double settle_lag_ks = 400.0;
  double time_constant_kc = 0.0;
  // Band, in Hz: the pass band f_low <= |f| <= f_up costs nothing, everything else costs 1.
  double f_low_hz = 0.0;
  double f_up_hz = 0.0;
  // Combined weights, a >= 0, b >= 0, not both zero.
  double weight_decay_a = 1.0;
  double weight_band_b = 1.0;
};

// k_c of a time-decay regularizer (validates mu, k_s or k_c).
double decay_time_constant(const Regularizer& reg);

// Q0 for lags kmin..kmax at the given sample rate (needed for the band). Throws
// std::invalid_argument naming the parameter when it is impossible (mu outside (0,1), k_s <= 0,
// f_low >= f_up, f_up above Nyquist, negative weights, kmin > kmax). None gives a zero matrix.
Eigen::MatrixXd lag_penalty(const Regularizer& reg, int kmin, int kmax, double sample_rate_hz);

std::string to_string(RegularizerKind kind);
// "none", "ridge", "decay", "band", "combined"; throws on anything else.
RegularizerKind parse_regularizer_kind(const std::string& name);
// One line for reports: "decay (mu=0.1, k_s=400 -> k_c=173.7)".
std::string describe(const Regularizer& reg);

}  // namespace rigdrive::sysid
