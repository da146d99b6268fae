// Kernels and their gradients: values against the closed forms, gradients against central
// finite differences.
#include "rigdrive/svr/kernel.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

namespace rigdrive::svr {
namespace {

TEST(SvrKernel, ValuesMatchClosedForms) {
  const Eigen::Vector3d a(0.5, -1.0, 2.0), b(1.5, 0.25, -0.5);
  Kernel rbf{KernelType::rbf, 0.3};
  EXPECT_NEAR(rbf(a, b), std::exp(-0.3 * (a - b).squaredNorm()), 1e-15);
  Kernel poly{KernelType::polynomial, 0.7, 1.5, 3};
  EXPECT_NEAR(poly(a, b), std::pow(0.7 * a.dot(b) + 1.5, 3), 1e-12);
  Kernel lin{KernelType::linear};
  EXPECT_NEAR(lin(a, b), a.dot(b), 1e-15);
}

TEST(SvrKernel, GammaDefaultsToOneOverInputs) {
  EXPECT_DOUBLE_EQ(Kernel{}.resolved(40).gamma, 0.025);
  EXPECT_DOUBLE_EQ((Kernel{KernelType::rbf, 2.0}.resolved(40).gamma), 2.0);
  EXPECT_THROW((Kernel{KernelType::polynomial, 1.0, 0.0, 0}.resolved(3)), std::invalid_argument);
}

TEST(SvrKernel, GradientMatchesFiniteDifferences) {
  const Eigen::VectorXd a = (Eigen::VectorXd(5) << 0.3, -0.2, 1.1, 0.0, -0.7).finished();
  const Eigen::VectorXd x = (Eigen::VectorXd(5) << -0.4, 0.5, 0.9, 0.2, 0.1).finished();
  for (const Kernel k : {Kernel{KernelType::rbf, 0.4}, Kernel{KernelType::polynomial, 0.5, 1.0, 3},
                         Kernel{KernelType::linear}}) {
    Eigen::VectorXd grad = Eigen::VectorXd::Zero(5);
    k.add_gradient_in_x(a.data(), x.data(), 5, 2.0, grad.data());
    for (Eigen::Index m = 0; m < 5; ++m) {
      const double h = 1e-6;
      Eigen::VectorXd xp = x, xm = x;
      xp(m) += h;
      xm(m) -= h;
      EXPECT_NEAR(grad(m), 2.0 * (k(a, xp) - k(a, xm)) / (2 * h), 1e-8) << to_string(k.type) << " input " << m;
    }
  }
}

TEST(SvrKernel, ParsesNamesAndRejectsUnknown) {
  EXPECT_EQ(parse_kernel_type("rbf"), KernelType::rbf);
  EXPECT_EQ(parse_kernel_type("poly"), KernelType::polynomial);
  EXPECT_EQ(parse_kernel_type("linear"), KernelType::linear);
  try {
    parse_kernel_type("sigmoid");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("sigmoid"), std::string::npos);
  }
}

}  // namespace
}  // namespace rigdrive::svr
