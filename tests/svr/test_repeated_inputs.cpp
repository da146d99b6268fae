// psi's training sets hold one record per play, and as the drive converges the plays repeat
// each other: rows of two records at the same instant have (nearly) equal inputs and different
// targets. Such a pair has eta at the floor kTau, and a p = 2 training on 6000 of those rows
// stepped one such pair back and forth until the stall guard stopped it (issue 16:
// svr/pair_step.hpp, pair_decrease). Here the same kind of set, small: every point given again
// with other targets.
#include "svr_test_data.hpp"

#include "rigdrive/svr/dual.hpp"
#include "rigdrive/svr/smo.hpp"

#include <gtest/gtest.h>

#include <random>

namespace rigdrive::svr {
namespace {

DualProblem repeated_plays(Eigen::Index points, Eigen::Index plays, double spread, unsigned seed) {
  const testing::Dataset ds = testing::make_dataset(points, 4, 2, 0.1, seed);
  std::mt19937 rng(seed + 1);
  std::uniform_real_distribution<double> e(-spread, spread);
  DualProblem prob;
  prob.inputs.resize(points * plays, 4);
  prob.targets.resize(points * plays, 2);
  for (Eigen::Index r = 0; r < plays; ++r)
    for (Eigen::Index i = 0; i < points; ++i) {
      prob.inputs.row(r * points + i) = ds.inputs.row(i);
      for (Eigen::Index k = 0; k < 2; ++k) prob.targets(r * points + i, k) = ds.targets(i, k) + e(rng);
    }
  prob.kernel = Kernel{KernelType::rbf, 0.25};
  prob.C = 1.0;
  prob.epsilon = 0.05;
  prob.loss_norm = LossNorm::two;
  return prob;
}

TEST(SvrRepeatedInputs, CertifiesWhenEveryPointComesAgain) {
  for (unsigned seed = 1; seed <= 4; ++seed) {
    const DualProblem prob = repeated_plays(300, 3, 1.0, seed);
    SmoOptions o;
    o.tolerance = 1e-3;
    const SmoResult r = solve_smo(prob, o);
    EXPECT_TRUE(r.converged) << "seed " << seed << ": gap " << r.gap << " after " << r.iterations << " iterations";
    EXPECT_LT(optimality_residual(prob, r.gamma, r.bias), o.tolerance) << "seed " << seed;
  }
}

}  // namespace
}  // namespace rigdrive::svr
