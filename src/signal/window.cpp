#include "rigdrive/signal/window.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace rigdrive::signal {

Eigen::VectorXd make_window(WindowKind kind, Eigen::Index n) {
  Eigen::VectorXd w(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const double phase = 2.0 * std::numbers::pi * static_cast<double>(i) / static_cast<double>(n);
    switch (kind) {
      case WindowKind::Rectangular: w[i] = 1.0; break;
      case WindowKind::Hann: w[i] = 0.5 - 0.5 * std::cos(phase); break;
      case WindowKind::Hamming: w[i] = 0.54 - 0.46 * std::cos(phase); break;
    }
  }
  return w;
}

WindowKind parse_window(const std::string& name) {
  if (name == "hann" || name == "hanning") return WindowKind::Hann;
  if (name == "hamming") return WindowKind::Hamming;
  if (name == "rect" || name == "rectangular" || name == "boxcar") return WindowKind::Rectangular;
  throw std::invalid_argument("unknown window '" + name + "' (use hann, hamming or rect)");
}

void apply_end_tapers(Eigen::Ref<Eigen::MatrixXd> x, Eigen::Index taper) {
  if (taper <= 0) return;
  taper = std::min(taper, x.rows() / 2);
  for (Eigen::Index i = 0; i < taper; ++i) {
    const double g = 0.5 - 0.5 * std::cos(std::numbers::pi * static_cast<double>(i) / static_cast<double>(taper));
    x.row(i) *= g;
    x.row(x.rows() - 1 - i) *= g;
  }
}

}  // namespace rigdrive::signal
