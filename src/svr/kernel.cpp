#include "rigdrive/svr/kernel.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace rigdrive::svr {
namespace {

// Four partial sums: the inner loop of every kernel row, written so the compiler can keep
// independent accumulators without -ffast-math.
double dot(const double* a, const double* b, Eigen::Index n) {
  double s0 = 0, s1 = 0, s2 = 0, s3 = 0;
  Eigen::Index k = 0;
  for (; k + 4 <= n; k += 4) {
    s0 += a[k] * b[k];
    s1 += a[k + 1] * b[k + 1];
    s2 += a[k + 2] * b[k + 2];
    s3 += a[k + 3] * b[k + 3];
  }
  for (; k < n; ++k) s0 += a[k] * b[k];
  return (s0 + s1) + (s2 + s3);
}

double squared_distance(const double* a, const double* b, Eigen::Index n) {
  double s0 = 0, s1 = 0, s2 = 0, s3 = 0;
  Eigen::Index k = 0;
  for (; k + 4 <= n; k += 4) {
    const double e0 = a[k] - b[k], e1 = a[k + 1] - b[k + 1];
    const double e2 = a[k + 2] - b[k + 2], e3 = a[k + 3] - b[k + 3];
    s0 += e0 * e0;
    s1 += e1 * e1;
    s2 += e2 * e2;
    s3 += e3 * e3;
  }
  for (; k < n; ++k) s0 += (a[k] - b[k]) * (a[k] - b[k]);
  return (s0 + s1) + (s2 + s3);
}

}  // namespace

Kernel Kernel::resolved(Eigen::Index n_inputs) const {
  if (n_inputs < 1) throw std::invalid_argument("kernel: the inputs must have at least one dimension");
  Kernel k = *this;
  if (!std::isfinite(gamma) || !std::isfinite(coef0))
    throw std::invalid_argument("kernel: gamma and coef0 must be finite");
  if (k.gamma <= 0.0) k.gamma = 1.0 / static_cast<double>(n_inputs);
  if (type == KernelType::polynomial && degree < 1)
    throw std::invalid_argument("kernel: polynomial degree must be >= 1, got " + std::to_string(degree));
  return k;
}

double Kernel::operator()(const double* a, const double* b, Eigen::Index n) const {
  switch (type) {
    case KernelType::rbf: return std::exp(-gamma * squared_distance(a, b, n));
    case KernelType::polynomial: return std::pow(gamma * dot(a, b, n) + coef0, degree);
    case KernelType::linear: return dot(a, b, n);
  }
  return 0.0;
}

void Kernel::add_gradient_in_x(const double* a, const double* x, Eigen::Index n, double weight,
                               double* out) const {
  switch (type) {
    case KernelType::rbf: {
      // d/dx exp(-g ||a - x||^2) = 2 g (a - x) k(a, x)
      const double w = weight * 2.0 * gamma * std::exp(-gamma * squared_distance(a, x, n));
      for (Eigen::Index k = 0; k < n; ++k) out[k] += w * (a[k] - x[k]);
      return;
    }
    case KernelType::polynomial: {
      const double base = gamma * dot(a, x, n) + coef0;
      const double w = weight * degree * gamma * std::pow(base, degree - 1);
      for (Eigen::Index k = 0; k < n; ++k) out[k] += w * a[k];
      return;
    }
    case KernelType::linear:
      for (Eigen::Index k = 0; k < n; ++k) out[k] += weight * a[k];
      return;
  }
}

std::string_view to_string(KernelType type) {
  switch (type) {
    case KernelType::rbf: return "rbf";
    case KernelType::polynomial: return "polynomial";
    case KernelType::linear: return "linear";
  }
  return "?";
}

KernelType parse_kernel_type(std::string_view name) {
  if (name == "rbf") return KernelType::rbf;
  if (name == "polynomial" || name == "poly") return KernelType::polynomial;
  if (name == "linear") return KernelType::linear;
  throw std::invalid_argument("unknown kernel '" + std::string(name) +
                              "' (supported: rbf, polynomial, linear)");
}

}  // namespace rigdrive::svr
