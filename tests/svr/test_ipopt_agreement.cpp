// d > 1: our SMO against the Ipopt reference solver of the same dual (a different algorithm: an
// interior point method on a smooth reformulation), for p = 1, 2, infinity. The objectives agree
// to 1e-5 relative, and the SMO solution satisfies the optimality conditions (residual below the
// tolerance), checked by optimality_residual from a gradient recomputed from scratch.
#include "rigdrive/svr/ipopt_solver.hpp"
#include "rigdrive/svr/smo.hpp"

#include "svr_test_data.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <tuple>

namespace rigdrive::svr {
namespace {

struct Case {
  LossNorm p;
  int d;
  unsigned seed;
};

DualProblem make_problem(const Case& c) {
  const auto ds = testing::make_dataset(120, 3, c.d, 0.2, c.seed);
  DualProblem prob;
  prob.inputs = ds.inputs;
  prob.targets = ds.targets;
  prob.kernel = Kernel{KernelType::rbf, 0.4};
  prob.C = 1.5;
  prob.epsilon = 0.15;
  prob.loss_norm = c.p;
  return prob;
}

// 1e-4: below ~1e-5 the single-precision kernel cache (as LIBSVM's Qfloat) limits the gradient.
constexpr double kTolerance = 1e-4;

// What both solvers must agree on, whether or not the SMO certified its own gap. A linear fit of
// a nonlinear function leaves every residual above eps: there every row is a support vector.
void expect_agreement(const DualProblem& prob, const SmoResult& smo, bool every_row_may_be_sv = false) {
  const IpoptResult ref = solve_ipopt(prob, 1e-11);
  ASSERT_TRUE(ref.converged) << "ipopt status " << ref.status;
  EXPECT_NEAR(smo.dual_objective, ref.dual_objective, 1e-5 * std::abs(ref.dual_objective))
      << "smo " << smo.dual_objective << " ipopt " << ref.dual_objective;
  // The solver's objective comes from its gradient, accumulated with single-precision kernel rows.
  EXPECT_NEAR(dual_objective(prob, smo.gamma), smo.dual_objective, 1e-6 * std::abs(smo.dual_objective));
  EXPECT_LT(optimality_residual(prob, smo.gamma, smo.bias), kTolerance);
  EXPECT_LT((smo.bias - ref.bias).cwiseAbs().maxCoeff(), 1e-4);  // b: Ipopt's multiplier of sum G = 0
  EXPECT_GT(smo.support_vectors, 0);
  if (every_row_may_be_sv) {
    EXPECT_LE(smo.support_vectors, prob.size());
  } else {
    EXPECT_LT(smo.support_vectors, prob.size());
  }
}

class SvrIpoptAgreement : public ::testing::TestWithParam<std::tuple<LossNorm, int, unsigned>> {};

// The full claim: the SMO stops by its own optimality gap (converged) and agrees with Ipopt.
TEST_P(SvrIpoptAgreement, ObjectivesAgreeAndSmoIsOptimal) {
  const auto [p, d, seed] = GetParam();
  const DualProblem prob = make_problem({p, d, seed});
  SmoOptions o;
  o.tolerance = kTolerance;
  const SmoResult smo = solve_smo(prob, o);
  ASSERT_TRUE(smo.converged) << "gap " << smo.gap << " after " << smo.iterations << " iterations";
  EXPECT_LT(smo.gap, kTolerance);
  expect_agreement(prob, smo);
}

// p = 2, d = 2, 3, 4, two data sets each (last session's failures were seed dependent: rows left
// at 1e-19 or 1e-13 inside their ball by rounding stalled the final phase).
INSTANTIATE_TEST_SUITE_P(EuclideanLoss, SvrIpoptAgreement,
                         ::testing::Combine(::testing::Values(LossNorm::two), ::testing::Values(2, 3, 4),
                                            ::testing::Values(1u, 23u)));

// The polyhedral losses p = 1 and infinity, d = 2, 3, three data sets each. Their optimality sets
// are faces and boxes, where the per-output averages of bias() give no partner guarantee; the
// solver certifies them with exact projections on the sets, the gap-minimising b and, failing
// a partner from there, the pair whose sets lie farthest apart (polyhedral_selection.hpp). Without
// them most of these stopped just above the tolerance, and p = infinity, d = 3, seed 26 far above.
INSTANTIATE_TEST_SUITE_P(PolyhedralLoss, SvrIpoptAgreement,
                         ::testing::Combine(::testing::Values(LossNorm::one, LossNorm::infinity),
                                            ::testing::Values(2, 3), ::testing::Values(24u, 25u, 26u)));

}  // namespace
}  // namespace rigdrive::svr

namespace rigdrive::svr {
namespace {

// The polynomial kernel (K of low rank) with d > 1 and p = 2: it crawled with the coordinate
// phase (gap 0.04 at tol 1e-3 on a 400-point set); steered by the bias from the first step it
// converges, and agrees with Ipopt.
class SvrIpoptOtherKernels : public ::testing::TestWithParam<std::tuple<KernelType, int>> {};

TEST_P(SvrIpoptOtherKernels, ConvergeAndAgree) {
  const auto [type, d] = GetParam();
  DualProblem prob = make_problem({LossNorm::two, d, 5u});
  prob.kernel = type == KernelType::linear ? Kernel{KernelType::linear} : Kernel{KernelType::polynomial, 0.5, 1.0, 2};
  SmoOptions o;
  o.tolerance = kTolerance;
  const SmoResult smo = solve_smo(prob, o);
  ASSERT_TRUE(smo.converged) << "gap " << smo.gap << " after " << smo.iterations << " iterations";
  expect_agreement(prob, smo);
}

INSTANTIATE_TEST_SUITE_P(LowRankKernels, SvrIpoptOtherKernels,
                         ::testing::Combine(::testing::Values(KernelType::polynomial), ::testing::Values(2, 3)));

// The linear kernel with d > 1 (a linear fit of a nonlinear function: every row on its ball or
// at zero, at times none free). d = 3, seeds 5 and 6 stopped by the stall guard at a gap of 1.5
// and 0.69 at tol 1e-4, steered from the b the last free row had left; steered from where the
// bound rows' rays meet, improved to the gap-minimising b (sphere_selection.cpp, select_without_free_rows),
// they converge. d = 2, seed 5 stalled even so, at a gap of 0.08 .. 0.17: at its optimum 118 rows
// are on their balls, 2 at zero and none free, and for d = 2 two rows on their balls cannot turn
// together, so pair steps chase one row in and out of its ball. Newton's method on the optimality
// conditions of the structure reached (sphere_newton.hpp) finishes it: gap 1e-10 after two
// finishes. d = 4 seed 5 is here for the tangent spaces of d - 1 = 3.
class SvrIpoptLinearKernel : public ::testing::TestWithParam<std::tuple<int, unsigned>> {};

TEST_P(SvrIpoptLinearKernel, ConvergeAndAgree) {
  const auto [d, seed] = GetParam();
  DualProblem prob = make_problem({LossNorm::two, d, seed});
  prob.kernel = Kernel{KernelType::linear};
  SmoOptions o;
  o.tolerance = kTolerance;
  const SmoResult smo = solve_smo(prob, o);
  std::printf("linear kernel d=%d seed %u: %lld iterations, %lld Newton finishes, gap %.3g\n", d, seed,
              static_cast<long long>(smo.iterations), static_cast<long long>(smo.newton_finishes), smo.gap);
  ASSERT_TRUE(smo.converged) << "gap " << smo.gap << " after " << smo.iterations << " iterations";
  EXPECT_LT(smo.gap, kTolerance);
  expect_agreement(prob, smo, true);
}

INSTANTIATE_TEST_SUITE_P(LinearKernel, SvrIpoptLinearKernel,
                         ::testing::Values(std::tuple{3, 5u}, std::tuple{3, 6u}, std::tuple{3, 7u}, std::tuple{2, 6u},
                                           std::tuple{2, 7u}, std::tuple{2, 5u}, std::tuple{4, 5u}));


}  // namespace
}  // namespace rigdrive::svr
