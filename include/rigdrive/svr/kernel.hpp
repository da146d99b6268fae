#pragma once
// Kernels of the support vector regression, k(a, b) on (standardized) input vectors, with the
// gradient in the second argument that predict-correct needs for d psi / d x.

#include <Eigen/Core>

#include <cmath>

#include <string>
#include <string_view>

namespace rigdrive::svr {

enum class KernelType { rbf, polynomial, linear };

// rbf:        exp(-gamma ||a - b||^2)              (the default)
// polynomial: (gamma a.b + coef0)^degree
// linear:     a.b
// gamma <= 0 means "1 / number of inputs", LIBSVM's default, resolved by `resolved(n)`.
struct Kernel {
  KernelType type = KernelType::rbf;
  double gamma = 0.0;
  double coef0 = 0.0;
  int degree = 3;

  // The same kernel with gamma fixed for n inputs. Throws on degree < 1 or non-finite values.
  Kernel resolved(Eigen::Index n_inputs) const;

  double operator()(const double* a, const double* b, Eigen::Index n) const;
  // k(a, b) from a.b, |a|^2 and |b|^2, which is all that any of the three needs: a whole kernel
  // row is then one matrix-vector product (as LIBSVM's x_square trick; the row is stored in
  // single precision, far coarser than the rounding of |a|^2 + |b|^2 - 2 a.b).
  double from_dot(double ab, double aa, double bb) const {
    switch (type) {
      case KernelType::rbf: {
        const double d2 = aa + bb - 2.0 * ab;
        return std::exp(-gamma * (d2 > 0 ? d2 : 0.0));
      }
      case KernelType::polynomial: return std::pow(gamma * ab + coef0, degree);
      case KernelType::linear: return ab;
    }
    return 0.0;
  }
  double operator()(const Eigen::Ref<const Eigen::VectorXd>& a,
                    const Eigen::Ref<const Eigen::VectorXd>& b) const {
    return (*this)(a.data(), b.data(), a.size());
  }
  // d k(a, x) / d x, accumulated as out += weight * gradient (n entries).
  void add_gradient_in_x(const double* a, const double* x, Eigen::Index n, double weight,
                         double* out) const;
};

std::string_view to_string(KernelType type);
// "rbf", "polynomial" (or "poly"), "linear"; throws std::invalid_argument naming the text.
KernelType parse_kernel_type(std::string_view name);

}  // namespace rigdrive::svr
