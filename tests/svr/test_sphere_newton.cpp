// Newton's finish of the p = 2 dual (svr/sphere_newton.hpp) against Ipopt (an interior point
// method on a smooth reformulation of the whole dual, a different algorithm) and the dual's own
// optimality conditions (dual.hpp): started from Ipopt's solution turned by 1e-3 rad per row (and
// its b moved), it must reach the optimum, for d = 2, 3 and 4 (tangent spaces of 1, 2 and 3
// dimensions), with and without free rows.
#include "svr/sphere_newton.hpp"

#include "rigdrive/svr/ipopt_solver.hpp"

#include "rigdrive/svr/dual.hpp"

#include "svr_test_data.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <tuple>
#include <vector>

namespace rigdrive::svr::detail {
namespace {

class SphereNewtonAgainstIpopt : public ::testing::TestWithParam<std::tuple<int, unsigned, KernelType>> {};

TEST_P(SphereNewtonAgainstIpopt, ReturnsToTheOptimumOfItsStructure) {
  const auto [d, seed, kernel] = GetParam();
  const auto ds = testing::make_dataset(120, 3, d, 0.2, seed);
  DualProblem prob;
  prob.inputs = ds.inputs;
  prob.targets = ds.targets;
  prob.kernel = kernel == KernelType::linear ? Kernel{KernelType::linear} : Kernel{KernelType::rbf, 0.4};
  prob.C = 1.5;
  prob.epsilon = 0.15;
  prob.loss_norm = LossNorm::two;
  const IpoptResult ref = solve_ipopt(prob, 1e-12);
  ASSERT_TRUE(ref.converged);

  // The structure of Ipopt's solution: an interior point leaves its zeros at ~1e-6 and its bound
  // rows ~1e-8 inside the ball.
  std::vector<Eigen::Index> bound, free_rows;
  for (Eigen::Index i = 0; i < prob.size(); ++i) {
    const double n = ref.gamma.row(i).norm();
    if (n > prob.C * (1 - 1e-6)) {
      bound.push_back(i);
    } else if (n > 1e-4 * prob.C) {
      free_rows.push_back(i);
    }
  }
  std::vector<Eigen::Index> rows = bound;
  rows.insert(rows.end(), free_rows.begin(), free_rows.end());
  const auto m = static_cast<Eigen::Index>(rows.size());
  Eigen::MatrixXd K(m, m), Y(m, d), expected(m, d);
  for (Eigen::Index r = 0; r < m; ++r) {
    const Eigen::Index i = rows[static_cast<std::size_t>(r)];
    for (Eigen::Index c = 0; c < m; ++c) {
      const Eigen::Index j = rows[static_cast<std::size_t>(c)];
      K(r, c) = prob.kernel(prob.inputs.row(i).transpose(), prob.inputs.row(j).transpose());
    }
    Y.row(r) = prob.targets.row(i);
    expected.row(r) = ref.gamma.row(i);
    if (r < static_cast<Eigen::Index>(bound.size())) expected.row(r) *= prob.C / expected.row(r).norm();
  }

  // The start: every row turned by a small random rotation (bound rows kept on the ball).
  std::mt19937 rng(seed);
  std::normal_distribution<double> N(0.0, 1.0);
  Eigen::MatrixXd G = expected;
  for (Eigen::Index r = 0; r < m; ++r) {
    Eigen::VectorXd kick(d);
    for (Eigen::Index k = 0; k < d; ++k) kick(k) = N(rng);
    const Eigen::VectorXd row = G.row(r).transpose();
    kick -= kick.dot(row) / row.squaredNorm() * row;  // tangential
    const Eigen::VectorXd moved = row + 1e-3 * row.norm() * kick.normalized();
    G.row(r) = (moved * (row.norm() / moved.norm())).transpose();
  }
  Eigen::VectorXd b = ref.bias + Eigen::VectorXd::Constant(d, 1e-3);

  const SphereNewtonResult res =
      solve_on_spheres(K, Y, prob.C, prob.epsilon, static_cast<Eigen::Index>(bound.size()), G, b, 1e-10);
  std::printf("d=%d seed %u: %zu bound, %zu free, %d Newton iterations, residual %.3g\n", d, seed, bound.size(),
              free_rows.size(), res.iterations, res.residual);
  ASSERT_TRUE(res.converged) << "residual " << res.residual << " after " << res.iterations << " iterations";
  EXPECT_LE(res.iterations, 8);  // quadratic: a handful from 1e-3 rad away
  // The point is the dual's optimum: its optimality conditions recomputed from scratch (zero rows
  // included, which Newton did not see) hold to rounding, and its objective is at least as good
  // as Ipopt's and within Ipopt's accuracy of it. Ipopt's own point is not as exact (its barrier
  // keeps zeros at ~1e-6 and bound rows inside their balls: optimality residual up to 0.13 here,
  // objective up to 4e-6 worse), so the entries are compared at that accuracy.
  Eigen::MatrixXd gamma = Eigen::MatrixXd::Zero(prob.size(), d);
  for (Eigen::Index r = 0; r < m; ++r) gamma.row(rows[static_cast<std::size_t>(r)]) = G.row(r);
  const double objective = dual_objective(prob, gamma);
  EXPECT_LT(optimality_residual(prob, gamma, b), 1e-9);
  EXPECT_LE(objective, ref.dual_objective + 1e-12 * std::abs(ref.dual_objective));
  EXPECT_NEAR(objective, ref.dual_objective, 1e-6 * std::abs(ref.dual_objective));
  EXPECT_LT((G - expected).cwiseAbs().maxCoeff(), 1e-4);
  EXPECT_LT((b - ref.bias).cwiseAbs().maxCoeff(), 1e-4);
  for (Eigen::Index r = 0; r < static_cast<Eigen::Index>(bound.size()); ++r)
    EXPECT_NEAR(G.row(r).norm(), prob.C, 1e-12 * prob.C);
}

// The linear kernel (no free row at these optima) and the RBF kernel (free rows).
INSTANTIATE_TEST_SUITE_P(Structures, SphereNewtonAgainstIpopt,
                         ::testing::Values(std::tuple{2, 5u, KernelType::linear}, std::tuple{3, 5u, KernelType::linear},
                                           std::tuple{4, 5u, KernelType::linear}, std::tuple{2, 5u, KernelType::rbf},
                                           std::tuple{3, 6u, KernelType::rbf}));

// Outside its structure it says so instead of returning a wrong point: a row inside the tube
// declared bound (its residual cannot point along it from outside the tube).
TEST(SphereNewton, FailsWhenABoundRowBelongsInsideTheTube) {
  Eigen::MatrixXd K = Eigen::MatrixXd::Identity(2, 2), Y(2, 2), G(2, 2);
  Y << 0.01, 0.0, -0.01, 0.0;  // residuals far inside eps = 0.5
  G << 1.0, 0.0, -1.0, 0.0;
  Eigen::VectorXd b = Eigen::VectorXd::Zero(2);
  const SphereNewtonResult res = solve_on_spheres(K, Y, 1.0, 0.5, 2, G, b, 1e-10);
  EXPECT_FALSE(res.converged);
}

}  // namespace
}  // namespace rigdrive::svr::detail
