// p = 1 and infinity on a set of the size the nonlinear model trains on (1000 samples of 40
// inputs, bench_svr_smo's data at a tenth of its size), not only on the 120-point sets of the
// Ipopt agreement: the solver must certify its own gap there too.
#include "rigdrive/svr/dual.hpp"
#include "rigdrive/svr/smo.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace rigdrive::svr {
namespace {

// The bench's function: f_k(x) = sin(a_k.x) + 0.25 cos(b_k.x) (a_k.x), a_k, b_k random of norm
// ~2.5, inputs of unit variance, noise uniform in +-0.2.
DualProblem bench_like(Eigen::Index l, Eigen::Index d, LossNorm p) {
  constexpr int kInputs = 40;
  std::mt19937 dirs(12345), rng(1);
  std::normal_distribution<double> nd(0.0, 1.0);
  std::uniform_real_distribution<double> in(-1.0, 1.0), noise(-0.2, 0.2);
  Eigen::MatrixXd A(d, kInputs), B(d, kInputs);
  for (Eigen::Index k = 0; k < d; ++k)
    for (int c = 0; c < kInputs; ++c) {
      A(k, c) = nd(dirs) * 2.5 / std::sqrt(kInputs);
      B(k, c) = nd(dirs) * 2.5 / std::sqrt(kInputs);
    }
  DualProblem prob;
  prob.inputs.resize(l, kInputs);
  prob.targets.resize(l, d);
  for (Eigen::Index i = 0; i < l; ++i) {
    for (int c = 0; c < kInputs; ++c) prob.inputs(i, c) = std::sqrt(3.0) * in(rng);
    for (Eigen::Index k = 0; k < d; ++k) {
      const double a = A.row(k).dot(prob.inputs.row(i)), b = B.row(k).dot(prob.inputs.row(i));
      prob.targets(i, k) = std::sin(a) + 0.25 * std::cos(b) * a + noise(rng);
    }
  }
  prob.kernel = Kernel{KernelType::rbf, 0.025};
  prob.C = 1.0;
  prob.epsilon = 0.1;
  prob.loss_norm = p;
  return prob;
}

class SvrPolyhedralScale : public ::testing::TestWithParam<LossNorm> {};

TEST_P(SvrPolyhedralScale, CertifiesOnAThousandSamples) {
  const DualProblem prob = bench_like(1000, 2, GetParam());
  SmoOptions o;
  o.tolerance = 1e-3;
  const SmoResult r = solve_smo(prob, o);
  ASSERT_TRUE(r.converged) << "gap " << r.gap << " after " << r.iterations << " iterations";
  EXPECT_LT(r.gap, o.tolerance);
  // Independently of the solver's own bookkeeping: the gradient recomputed from scratch.
  EXPECT_LT(optimality_residual(prob, r.gamma, r.bias), o.tolerance);
}

INSTANTIATE_TEST_SUITE_P(PolyhedralLoss, SvrPolyhedralScale, ::testing::Values(LossNorm::one, LossNorm::infinity));

}  // namespace
}  // namespace rigdrive::svr
