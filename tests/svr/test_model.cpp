// The trained model: analytic gradient against finite differences, the standardization as part of
// the model, warm start, solver options that must not change the answer, and clear errors.
#include "rigdrive/svr/train.hpp"

#include "svr_test_data.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <stdexcept>

namespace rigdrive::svr {
namespace {

TrainOptions options_for(Eigen::Index d) {
  TrainOptions o;
  o.C = 2.0;
  o.epsilon = 0.05;
  o.kernel = Kernel{KernelType::rbf, 0.5};
  o.smo.tolerance = d == 1 ? 1e-6 : 1e-5;
  return o;
}

TEST(SvrModel, GradientMatchesFiniteDifferences) {
  const auto ds = testing::make_dataset(150, 3, 2, 0.1, 5);
  for (const Kernel k : {Kernel{KernelType::rbf, 0.5}, Kernel{KernelType::polynomial, 0.3, 1.0, 3},
                         Kernel{KernelType::linear}}) {
    TrainOptions o = options_for(2);
    o.kernel = k;
    o.smo.tolerance = 1e-3;
    const Model m = train(ds.inputs, ds.targets, o);
    const Eigen::Vector3d x(0.3, -0.8, 1.2);
    const Eigen::MatrixXd jac = m.gradient(x);
    ASSERT_EQ(jac.rows(), 2);
    ASSERT_EQ(jac.cols(), 3);
    for (Eigen::Index c = 0; c < 3; ++c) {
      const double h = 1e-5;
      Eigen::Vector3d xp = x, xm = x;
      xp(c) += h;
      xm(c) -= h;
      const Eigen::VectorXd fd = (m.predict(xp) - m.predict(xm)) / (2 * h);
      EXPECT_LT((jac.col(c) - fd).cwiseAbs().maxCoeff(), 1e-6 * (1 + jac.col(c).cwiseAbs().maxCoeff()))
          << to_string(k.type) << " input " << c;
    }
  }
}

TEST(SvrModel, StandardizationMakesUnitsIrrelevant) {
  auto ds = testing::make_dataset(200, 3, 2, 0.1, 6);
  const Model a = train(ds.inputs, ds.targets, options_for(2));
  Eigen::MatrixXd scaled = ds.inputs;
  scaled.col(0) = scaled.col(0) * 1000.0 + Eigen::VectorXd::Constant(scaled.rows(), 50.0);  // mm and an offset
  scaled.col(2) *= 1e-3;
  const Model b = train(scaled, ds.targets, options_for(2));
  Eigen::Vector3d x(0.5, -0.25, 1.0), xs = x;
  xs(0) = xs(0) * 1000.0 + 50.0;
  xs(2) *= 1e-3;
  // Same problem up to rounding, solved to tolerance 1e-5 along slightly different paths.
  EXPECT_LT((a.predict(x) - b.predict(xs)).cwiseAbs().maxCoeff(), 1e-4);
}

TEST(SvrModel, PredictionReproducesTheDualGradient) {
  // On the training inputs psi(x_i) = sum_j Gamma_j k_ij + b: check a direct sum over the support
  // vectors against predict (the model must have kept every nonzero Gamma).
  const auto ds = testing::make_dataset(120, 2, 2, 0.1, 7);
  TrainOptions o = options_for(2);
  o.standardize = false;
  TrainReport rep;
  const Model m = train(ds.inputs, ds.targets, o, &rep);
  const Kernel k = o.kernel.resolved(2);
  for (Eigen::Index i = 0; i < 120; i += 17) {
    Eigen::VectorXd direct = m.bias;
    for (Eigen::Index j = 0; j < 120; ++j)
      direct += k(ds.inputs.row(j).transpose().eval(), ds.inputs.row(i).transpose().eval()) * rep.gamma.row(j).transpose();
    EXPECT_LT((m.predict(ds.inputs.row(i).transpose()) - direct).cwiseAbs().maxCoeff(), 1e-12);
  }
}

// Warm start as observe-adapt uses it (control::TrainingSet): the set grows record by record and
// each training starts from the previous dual, new rows at Gamma = 0. At every size the warm run
// reaches the cold run's optimum, and over the growth it needs fewer iterations. A third new rows
// start far from optimal and the bias moves, so much of a cold run's work is redone: the saving
// is ~10 %, not the ~0 of an unchanged set (tested below), and one data set's d = 2 run can take
// more (seed 8, 400 -> 500 rows: 8535 warm, 6844 cold, once the pair step became exact), so the
// claim is over four data sets. Measured here (300 -> 400 -> 500 rows, seeds 8..11): d = 2 47439
// iterations warm, 51576 cold. Deterministic: no timing is involved.
TEST(SvrSolver, WarmStartOnAGrowingSetSavesIterations) {
  for (const Eigen::Index d : {1, 2}) {
    std::int64_t cold_total = 0, warm_total = 0;
    for (unsigned seed = 8; seed < 12; ++seed) {
      const auto ds = testing::make_dataset(500, 3, d, 0.1, seed);
      TrainOptions o = options_for(d);
      o.smo.tolerance = 1e-3;
      // Standardization is refit on a grown set; raw inputs keep the kernel, so the start is like for like.
      o.standardize = false;
      Eigen::MatrixXd previous;
      for (Eigen::Index l = 300; l <= 500; l += 100) {
        TrainReport cold, warm;
        train(ds.inputs.topRows(l), ds.targets.topRows(l), o, &cold);
        TrainOptions w = o;
        if (previous.size() > 0) {
          w.smo.initial_gamma = Eigen::MatrixXd::Zero(l, d);
          w.smo.initial_gamma.topRows(previous.rows()) = previous;
        }
        train(ds.inputs.topRows(l), ds.targets.topRows(l), w, &warm);
        ASSERT_TRUE(cold.converged && warm.converged) << "d " << d << " l " << l << " seed " << seed;
        EXPECT_NEAR(warm.dual_objective, cold.dual_objective, 1e-4 * std::abs(cold.dual_objective)) << "d " << d;
        if (previous.size() > 0) {
          cold_total += cold.iterations;
          warm_total += warm.iterations;
        }
        previous = warm.gamma;
      }
    }
    std::printf("warm start d=%ld on a growing set (4 data sets): %lld iterations warm, %lld cold\n",
                static_cast<long>(d), static_cast<long long>(warm_total), static_cast<long long>(cold_total));
    EXPECT_LT(warm_total, cold_total) << "d " << d;
  }
}

// Tighter: from the optimum of the same set a warm start has nothing to do.
TEST(SvrSolver, WarmStartFromTheOptimumStopsAtOnce) {
  for (const Eigen::Index d : {1, 2}) {
    const auto ds = testing::make_dataset(300, 3, d, 0.1, 8);
    TrainOptions o = options_for(d);
    o.standardize = false;
    TrainReport cold, warm;
    train(ds.inputs, ds.targets, o, &cold);
    o.smo.initial_gamma = cold.gamma;
    train(ds.inputs, ds.targets, o, &warm);
    ASSERT_TRUE(warm.converged);
    EXPECT_LT(warm.iterations, cold.iterations / 20) << "d " << d;
    EXPECT_NEAR(warm.dual_objective, cold.dual_objective, 1e-6 * std::abs(cold.dual_objective));
  }
}

TEST(SvrSolver, CacheSizeAndShrinkingDoNotChangeTheAnswer) {
  // d = 1: the LIBSVM-certified path; d > 1 with a tiny cache runs into the bias-phase stall slowly.
  const auto ds = testing::make_dataset(300, 3, 1, 0.1, 9);
  TrainOptions o = options_for(1);
  TrainReport base, tiny_cache, no_shrink;
  train(ds.inputs, ds.targets, o, &base);
  o.smo.cache_mb = 0.02;  // 17 rows of 300: forces eviction and recomputation
  train(ds.inputs, ds.targets, o, &tiny_cache);
  o.smo.cache_mb = 100;
  o.smo.shrinking = false;
  train(ds.inputs, ds.targets, o, &no_shrink);
  EXPECT_NEAR(tiny_cache.dual_objective, base.dual_objective, 1e-6 * std::abs(base.dual_objective));
  EXPECT_NEAR(no_shrink.dual_objective, base.dual_objective, 1e-5 * std::abs(base.dual_objective));
}

TEST(SvrSolver, ProgressIsReportedAndCanStop) {
  const auto ds = testing::make_dataset(300, 3, 2, 0.1, 10);
  TrainOptions o = options_for(2);
  int calls = 0;
  o.smo.progress_every = 10;
  o.smo.progress = [&](const SmoProgress& p) {
    ++calls;
    EXPECT_GT(p.iterations, 0);
    return calls < 3;
  };
  TrainReport rep;
  train(ds.inputs, ds.targets, o, &rep);
  EXPECT_EQ(calls, 3);
  EXPECT_FALSE(rep.converged);
  EXPECT_EQ(rep.iterations, 30);
}

template <typename F>
void expect_error_mentions(F&& f, const std::string& what) {
  try {
    f();
    ADD_FAILURE() << "no exception, expected one mentioning '" << what << "'";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
  }
}

TEST(SvrErrors, BadInputIsRejectedClearly) {
  const auto ds = testing::make_dataset(20, 2, 2, 0.1, 1);
  TrainOptions o;
  o.C = 0;
  expect_error_mentions([&] { train(ds.inputs, ds.targets, o); }, "C must be > 0");
  o.C = 1;
  o.epsilon = -0.1;
  expect_error_mentions([&] { train(ds.inputs, ds.targets, o); }, "epsilon must be >= 0");
  o.epsilon = 0.1;
  Eigen::MatrixXd bad = ds.inputs;
  bad(7, 1) = std::numeric_limits<double>::quiet_NaN();
  expect_error_mentions([&] { train(bad, ds.targets, o); }, "sample 8");
  Eigen::MatrixXd badt = ds.targets;
  badt(3, 0) = std::numeric_limits<double>::infinity();
  expect_error_mentions([&] { train(ds.inputs, badt, o); }, "sample 4 has a NaN or Inf target");
  expect_error_mentions([&] { train(ds.inputs.topRows(10), ds.targets, o); }, "10 input rows but 20 target rows");
  expect_error_mentions([&] { train(Eigen::MatrixXd(0, 2), Eigen::MatrixXd(0, 2), o); }, "empty");
  expect_error_mentions([] { loss_norm_from_number(3.0); }, "unsupported loss norm");
  expect_error_mentions([] { parse_loss_norm("0.5"); }, "supported: 1, 2, inf");
  const Model m = train(ds.inputs, ds.targets, o);
  expect_error_mentions([&] { m.predict(Eigen::Vector3d::Zero()); }, "expects 2");
}

}  // namespace
}  // namespace rigdrive::svr
