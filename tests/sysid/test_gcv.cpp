// The automatic gamma: generalized cross-validation must land where held-out data say it should.

#include "plants.hpp"

#include "rigdrive/sysid/gcv.hpp"
#include "rigdrive/sysid/identify.hpp"

#include <Eigen/Cholesky>
#include <gtest/gtest.h>

using namespace rigdrive;
using namespace rigdrive::sysid;
using namespace rigdrive::sysid::testing;

TEST(GcvGamma, ScoreMatchesDirectResidualAndTrace) {
  // V(gamma) from the eigen decomposition against the explicit regressor's RSS and hat trace.
  const Eigen::MatrixXd r = white_noise(300, 2, 31), d = white_noise(300, 1, 32);
  const NormalEquations ne = lagged_normal_equations(r, d, -3, 4);
  const Eigen::MatrixXd q = Eigen::MatrixXd::Identity(16, 16);
  const GcvChoice choice = choose_gamma_gcv(ne, q, 300);
  const Eigen::MatrixXd phi = explicit_regressor(r, -3, 4);
  const Eigen::MatrixXd a = phi.transpose() * phi + choice.gamma * q;
  const Eigen::MatrixXd h = a.ldlt().solve(phi.transpose() * d);
  const double rss = (d - phi * h).squaredNorm();
  const double df = (phi * a.ldlt().solve(phi.transpose())).trace();
  const double v = rss / 300.0 / std::pow(1.0 - df / 300.0, 2);
  EXPECT_NEAR(choice.effective_parameters, df, 1e-8 * df);
  EXPECT_NEAR(choice.score, v, 1e-8 * v);
  // It is the minimum of the scanned grid (to the refinement's resolution).
  EXPECT_LE(choice.score, choice.grid_score.minCoeff() * (1.0 + 1e-12));
}

TEST(GcvGamma, ChoosesAGammaThatPredictsHeldOutDataWell) {
  const Eigen::Matrix2d mixing = (Eigen::Matrix2d() << 1.0, 0.3, -0.2, 0.8).finished();
  const auto plant = diagonal_plant({1.0, -2.5, 1.0}, {1.0, 0.5}, mixing);
  Eigen::MatrixXd drive = low_pass(white_noise(5000, 2, 41), 0.3);
  const Eigen::MatrixXd clean = run_plant(plant, drive);
  const Eigen::MatrixXd response = clean + white_noise(5000, 2, 42) * 0.3 * clean.norm() / std::sqrt(10000.0);
  IdentifyOptions o;
  o.kmin = -80;
  o.kmax = 80;
  o.regularizer.kind = RegularizerKind::TimeDecay;
  o.regularizer.settle_lag_ks = 40.0;
  o.holdout_fraction = 0.3;
  o.auto_gamma = true;
  const Identification chosen = identify_inverse_fir(history(drive), history(response), o);
  EXPECT_TRUE(chosen.fit.gamma_from_gcv);
  EXPECT_GT(chosen.fit.gamma, 0.0);
  double best = std::numeric_limits<double>::infinity();
  o.auto_gamma = false;
  for (double g : {1e-2, 1e-1, 1.0, 10.0, 100.0, 1e3, 1e4}) {
    o.gamma = g;
    best = std::min(best, identify_inverse_fir(history(drive), history(response), o).fit.holdout_mse.sum());
  }
  o.regularizer.kind = RegularizerKind::None;
  o.gamma = 0.0;
  const double plain = identify_inverse_fir(history(drive), history(response), o).fit.holdout_mse.sum();
  const double ours = chosen.fit.holdout_mse.sum();
  EXPECT_LT(ours, plain) << "GCV gamma must beat no regularization on held-out data";
  EXPECT_LT(ours, 1.05 * best) << "within 5 % of the best gamma of a decade grid";
}
