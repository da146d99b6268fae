#include "rigdrive/sysid/regularizer.hpp"

#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>

namespace rigdrive::sysid {

namespace {

[[noreturn]] void bad(const std::string& what) { throw std::invalid_argument("regularizer: " + what); }

// Q_k, with the index slip of the printed formula fixed: the diagonal belongs to lag k itself,
// 1/e^2(k) = exp(2|k|/k_c) (alpha absorbed into gamma).
Eigen::MatrixXd time_decay(const Regularizer& reg, int kmin, int kmax) {
  const double kc = decay_time_constant(reg);
  const int r = kmax - kmin + 1;
  Eigen::VectorXd d(r);
  for (int p = 0; p < r; ++p) d[p] = std::exp(2.0 * std::abs(kmin + p) / kc);
  return d.asDiagonal();
}

// Q_theta: Toeplitz, [Q]_ij = delta_ij - (sin(th_up (i-j)) - sin(th_low (i-j))) / (pi (i-j)),
// the inverse DTFT of W^2 with W = 0 on the pass band and 1 elsewhere.
Eigen::MatrixXd band(const Regularizer& reg, int kmin, int kmax, double fs) {
  if (!(fs > 0.0) || !std::isfinite(fs)) bad("sample rate must be positive for the band preference");
  if (!(reg.f_low_hz >= 0.0)) bad("f_low must be >= 0 Hz, got " + std::to_string(reg.f_low_hz));
  if (!(reg.f_up_hz > reg.f_low_hz)) {
    bad("f_up (" + std::to_string(reg.f_up_hz) + " Hz) must be above f_low (" + std::to_string(reg.f_low_hz) + " Hz)");
  }
  if (reg.f_up_hz > fs / 2.0 * (1.0 + 1e-12)) {
    bad("f_up (" + std::to_string(reg.f_up_hz) + " Hz) is above the Nyquist frequency " + std::to_string(fs / 2.0) +
        " Hz");
  }
  const double th_low = 2.0 * std::numbers::pi * reg.f_low_hz / fs;
  const double th_up = 2.0 * std::numbers::pi * std::min(reg.f_up_hz, fs / 2.0) / fs;
  const int r = kmax - kmin + 1;
  Eigen::VectorXd first(r);
  first[0] = 1.0 - (th_up - th_low) / std::numbers::pi;
  for (int d = 1; d < r; ++d) {
    const double dd = static_cast<double>(d);
    first[d] = -(std::sin(th_up * dd) - std::sin(th_low * dd)) / (std::numbers::pi * dd);
  }
  Eigen::MatrixXd q(r, r);
  for (int i = 0; i < r; ++i) {
    for (int j = 0; j < r; ++j) q(i, j) = first[std::abs(i - j)];
  }
  return q;
}

}  // namespace

double decay_time_constant(const Regularizer& reg) {
  if (reg.time_constant_kc > 0.0) {
    if (!std::isfinite(reg.time_constant_kc)) bad("k_c must be finite");
    return reg.time_constant_kc;
  }
  if (reg.time_constant_kc < 0.0) bad("k_c must be positive, got " + std::to_string(reg.time_constant_kc));
  if (!(reg.mu > 0.0 && reg.mu < 1.0)) bad("mu must lie in (0, 1), got " + std::to_string(reg.mu));
  if (!(reg.settle_lag_ks > 0.0) || !std::isfinite(reg.settle_lag_ks)) {
    bad("k_s must be a positive lag, got " + std::to_string(reg.settle_lag_ks));
  }
  return reg.settle_lag_ks / std::log(1.0 / reg.mu);
}

Eigen::MatrixXd lag_penalty(const Regularizer& reg, int kmin, int kmax, double fs) {
  if (kmin > kmax) bad("kmin (" + std::to_string(kmin) + ") above kmax (" + std::to_string(kmax) + ")");
  const int r = kmax - kmin + 1;
  switch (reg.kind) {
    case RegularizerKind::None: return Eigen::MatrixXd::Zero(r, r);
    case RegularizerKind::Ridge: return Eigen::MatrixXd::Identity(r, r);
    case RegularizerKind::TimeDecay: return time_decay(reg, kmin, kmax);
    case RegularizerKind::Band: return band(reg, kmin, kmax, fs);
    case RegularizerKind::Combined: {
      if (!(reg.weight_decay_a >= 0.0) || !(reg.weight_band_b >= 0.0) ||
          !(reg.weight_decay_a + reg.weight_band_b > 0.0)) {
        bad("combined weights a, b must be >= 0 and not both zero, got a=" + std::to_string(reg.weight_decay_a) +
            " b=" + std::to_string(reg.weight_band_b));
      }
      Eigen::MatrixXd q = Eigen::MatrixXd::Zero(r, r);
      if (reg.weight_decay_a > 0.0) q += reg.weight_decay_a * time_decay(reg, kmin, kmax);
      if (reg.weight_band_b > 0.0) q += reg.weight_band_b * band(reg, kmin, kmax, fs);
      return q;
    }
  }
  bad("unknown kind");
}

std::string to_string(RegularizerKind kind) {
  switch (kind) {
    case RegularizerKind::None: return "none";
    case RegularizerKind::Ridge: return "ridge";
    case RegularizerKind::TimeDecay: return "decay";
    case RegularizerKind::Band: return "band";
    case RegularizerKind::Combined: return "combined";
  }
  return "?";
}

RegularizerKind parse_regularizer_kind(const std::string& name) {
  for (auto k : {RegularizerKind::None, RegularizerKind::Ridge, RegularizerKind::TimeDecay, RegularizerKind::Band,
                 RegularizerKind::Combined}) {
    if (name == to_string(k)) return k;
  }
  bad("unknown kind '" + name + "' (expected none, ridge, decay, band or combined)");
}

std::string describe(const Regularizer& reg) {
  std::ostringstream os;
  os << to_string(reg.kind);
  const bool decay = reg.kind == RegularizerKind::TimeDecay || reg.kind == RegularizerKind::Combined;
  const bool bandp = reg.kind == RegularizerKind::Band || reg.kind == RegularizerKind::Combined;
  if (decay || bandp) os << " (";
  if (reg.kind == RegularizerKind::Combined) os << "a=" << reg.weight_decay_a << ", b=" << reg.weight_band_b << ", ";
  if (decay) {
    if (reg.time_constant_kc > 0.0) {
      os << "k_c=" << reg.time_constant_kc;
    } else {
      os << "mu=" << reg.mu << ", k_s=" << reg.settle_lag_ks << " -> k_c=" << decay_time_constant(reg);
    }
  }
  if (decay && bandp) os << ", ";
  if (bandp) os << "f_low=" << reg.f_low_hz << " Hz, f_up=" << reg.f_up_hz << " Hz";
  if (decay || bandp) os << ")";
  return os.str();
}

}  // namespace rigdrive::sysid
