// GMRES (control/gmres.hpp) against dense linear algebra: with as many vectors as unknowns it is
// the exact solve; with fewer, the least-squares minimizer over the Krylov space, computed here
// from that space's explicit basis by a QR solve.

#include "rigdrive/control/gmres.hpp"

#include <gtest/gtest.h>

#include <random>

using namespace rigdrive;

namespace {

// A non-symmetric, well-conditioned operator on 6 x 2 matrices (12 unknowns).
struct Fixture {
  Eigen::MatrixXd a;  // 12 x 12 on the vectorized matrices
  Eigen::MatrixXd b{6, 2};
  Fixture() {
    std::mt19937 rng(5);
    std::normal_distribution<double> n(0.0, 1.0);
    a = Eigen::MatrixXd::Identity(12, 12) * 4.0;
    for (Eigen::Index i = 0; i < 12; ++i)
      for (Eigen::Index j = 0; j < 12; ++j) a(i, j) += 0.5 * n(rng);
    for (Eigen::Index i = 0; i < b.size(); ++i) b.data()[i] = n(rng);
  }
  Eigen::MatrixXd apply(const Eigen::MatrixXd& x) const {
    const Eigen::VectorXd v = a * Eigen::Map<const Eigen::VectorXd>(x.data(), x.size());
    return Eigen::Map<const Eigen::MatrixXd>(v.data(), x.rows(), x.cols());
  }
};

}  // namespace

TEST(Gmres, WithAsManyVectorsAsUnknownsItIsTheExactSolve) {
  const Fixture f;
  const control::GmresSolution s = control::gmres([&](const Eigen::MatrixXd& x) { return f.apply(x); }, f.b, 12);
  const Eigen::VectorXd exact = f.a.partialPivLu().solve(Eigen::Map<const Eigen::VectorXd>(f.b.data(), 12));
  EXPECT_LT((Eigen::Map<const Eigen::VectorXd>(s.x.data(), 12) - exact).norm(), 1e-9 * exact.norm());
  EXPECT_LE(s.vectors, 12);
  EXPECT_LT(s.relative_residual, 1e-9);
}

TEST(Gmres, WithFewerVectorsItMinimizesTheResidualOverTheKrylovSpace) {
  const Fixture f;
  const int k = 4;
  const control::GmresSolution s = control::gmres([&](const Eigen::MatrixXd& x) { return f.apply(x); }, f.b, k);
  EXPECT_EQ(s.vectors, k);
  // The Krylov space's explicit basis [b, A b, A^2 b, A^3 b] and min |b - A K c| by QR.
  Eigen::MatrixXd basis(12, k);
  basis.col(0) = Eigen::Map<const Eigen::VectorXd>(f.b.data(), 12);
  for (int i = 1; i < k; ++i) basis.col(i) = f.a * basis.col(i - 1);
  const Eigen::VectorXd c = (f.a * basis).colPivHouseholderQr().solve(basis.col(0));
  const Eigen::VectorXd best = basis * c;
  const Eigen::VectorXd x = Eigen::Map<const Eigen::VectorXd>(s.x.data(), 12);
  EXPECT_LT((x - best).norm(), 1e-8 * best.norm());
  const double residual = (basis.col(0) - f.a * x).norm() / basis.col(0).norm();
  EXPECT_NEAR(s.relative_residual, residual, 1e-9);
  EXPECT_GT(residual, 1e-3) << "4 vectors of 12 should leave a residual, or the test proves nothing";
}

TEST(Gmres, ANullRightHandSideGivesZeroWithoutApplyingTheOperator) {
  int applied = 0;
  const control::GmresSolution s = control::gmres(
      [&](const Eigen::MatrixXd& x) {
        ++applied;
        return x;
      },
      Eigen::MatrixXd::Zero(3, 2), 5);
  EXPECT_EQ(applied, 0);
  EXPECT_EQ(s.vectors, 0);
  EXPECT_TRUE(s.x.isZero());
}

TEST(Gmres, StopsWhenTheSpaceCloses) {
  // The identity: b's Krylov space is b itself, one vector solves it.
  const Eigen::MatrixXd b = Eigen::MatrixXd::Constant(4, 1, 2.0);
  const control::GmresSolution s = control::gmres([](const Eigen::MatrixXd& x) { return Eigen::MatrixXd(3.0 * x); }, b, 10);
  EXPECT_EQ(s.vectors, 1);
  EXPECT_TRUE(s.x.isApprox(b / 3.0, 1e-12));
}
