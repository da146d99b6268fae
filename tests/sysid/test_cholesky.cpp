// Both Cholesky backends on the same matrices: the solution against the residual of the system
// itself, the condition estimate against the exact 1-norm condition number from the inverse.

#include "plants.hpp"

#include "rigdrive/sysid/cholesky.hpp"

#include <Eigen/LU>

#include <gtest/gtest.h>

#include <vector>

using namespace rigdrive::sysid;
using rigdrive::sysid::testing::white_noise;

namespace {

std::vector<CholeskyBackend> backends() {
  std::vector<CholeskyBackend> b{CholeskyBackend::Eigen};
  if (lapack_linked()) b.push_back(CholeskyBackend::Lapack);
  return b;
}

double exact_rcond(const Eigen::MatrixXd& a) {
  const Eigen::MatrixXd inv = a.inverse();
  return 1.0 / (a.cwiseAbs().colwise().sum().maxCoeff() * inv.cwiseAbs().colwise().sum().maxCoeff());
}

}  // namespace

TEST(Cholesky, SolvesAndEstimatesTheCondition) {
  const Eigen::MatrixXd f = white_noise(300, 120, 3);
  // A Gram matrix with a spread of scales, like the lagged normal equations of mixed channels.
  Eigen::MatrixXd a = f.transpose() * f;
  a.diagonal().array() += 1e-3;
  const Eigen::VectorXd scale = Eigen::VectorXd::LinSpaced(120, 0.0, 3.0).array().exp();
  a = scale.asDiagonal() * a * scale.asDiagonal();
  const Eigen::MatrixXd b = white_noise(120, 3, 4);
  const double rc = exact_rcond(a);
  for (CholeskyBackend backend : backends()) {
    Eigen::MatrixXd work = a;
    work.triangularView<Eigen::StrictlyUpper>().setConstant(1e300);  // only the lower triangle may be read
    const CholeskyResult r = cholesky_solve(work, b, backend);
    ASSERT_TRUE(r.positive_definite) << backend_name(backend);
    EXPECT_LT((a * r.x - b).norm() / b.norm(), 1e-9) << backend_name(backend);
    // The estimators bound ||a^-1||_1 from below, so they may only overestimate rcond, and in
    // practice by a small factor.
    EXPECT_GE(r.rcond, 0.999 * rc) << backend_name(backend);
    EXPECT_LE(r.rcond, 10.0 * rc) << backend_name(backend);
  }
}

TEST(Cholesky, IndefiniteMatrixIsReportedNotSolved) {
  Eigen::MatrixXd a = Eigen::MatrixXd::Identity(5, 5);
  a(3, 3) = -1.0;
  for (CholeskyBackend backend : backends()) {
    Eigen::MatrixXd work = a;
    const CholeskyResult r = cholesky_solve(work, Eigen::MatrixXd::Ones(5, 2), backend);
    EXPECT_FALSE(r.positive_definite) << backend_name(backend);
    EXPECT_EQ(r.rcond, 0.0);
  }
}

TEST(Cholesky, MismatchedSizesThrow) {
  Eigen::MatrixXd a = Eigen::MatrixXd::Identity(4, 4);
  EXPECT_THROW(cholesky_solve(a, Eigen::MatrixXd::Ones(3, 1)), std::invalid_argument);
  if (!lapack_linked()) {
    EXPECT_THROW(cholesky_solve(a, Eigen::MatrixXd::Ones(4, 1), CholeskyBackend::Lapack), std::logic_error);
  }
}
