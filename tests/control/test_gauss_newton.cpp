// Gauss-Newton through the forward composite model (control/forward_composite.hpp): its Jacobian
// is the adjoint pair it claims to be, and on a rig whose gain saturates (a Hammerstein plant,
// y = h * tanh(u)), where linear iteration with the exact small-signal inverse crawls, the
// residual SVR's gradient along the drive gives the rig's real local gain and the iteration
// converges in a few plays.

#include "rigdrive/control/forward_composite.hpp"
#include "rigdrive/control/iteration.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

using namespace rigdrive;
using signal::TimeHistory;

namespace {

constexpr double kRate = 100.0;
const std::vector<double> kTaps{1.0, 0.5, 0.25};  // h: the small-signal forward FIR

sysid::InverseFir forward_fir() {
  std::vector<Eigen::MatrixXd> taps;
  for (double h : kTaps) taps.push_back(Eigen::MatrixXd::Constant(1, 1, h));
  return sysid::InverseFir(0, std::move(taps), kRate);
}

Eigen::MatrixXd convolve(const Eigen::MatrixXd& v) {
  Eigen::MatrixXd y = Eigen::MatrixXd::Zero(v.rows(), 1);
  for (Eigen::Index k = 0; k < v.rows(); ++k) {
    for (std::size_t i = 0; i < kTaps.size() && static_cast<Eigen::Index>(i) <= k; ++i) y(k, 0) += kTaps[i] * v(k - static_cast<Eigen::Index>(i), 0);
  }
  return y;
}

// Exact inverse of h (an IIR: h's zeros lie inside the unit circle).
Eigen::MatrixXd deconvolve(const Eigen::MatrixXd& y) {
  Eigen::MatrixXd u(y.rows(), 1);
  for (Eigen::Index k = 0; k < y.rows(); ++k) {
    double v = y(k, 0);
    for (std::size_t i = 1; i < kTaps.size() && static_cast<Eigen::Index>(i) <= k; ++i) v -= kTaps[i] * u(k - static_cast<Eigen::Index>(i), 0);
    u(k, 0) = v;
  }
  return u;
}

TimeHistory history(Eigen::MatrixXd x) {
  std::vector<signal::ChannelInfo> ch(static_cast<std::size_t>(x.cols()), {"CH", "m"});
  return TimeHistory(std::move(ch), kRate, std::move(x));
}

class SaturatingRig : public control::Rig {
 public:
  TimeHistory play(const TimeHistory& drive) override {
    ++plays;
    return history(convolve(drive.data().array().tanh().matrix()));
  }
  Eigen::Index drive_channels() const override { return 1; }
  Eigen::Index response_channels() const override { return 1; }
  double sample_rate() const override { return kRate; }
  std::string describe() const override { return "h * tanh(u)"; }
  int plays = 0;
};

Eigen::MatrixXd smooth_noise(Eigen::Index samples, double rms, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  Eigen::MatrixXd x(samples, 1);
  double a = 0.0;
  for (Eigen::Index k = 0; k < samples; ++k) x(k, 0) = a = 0.7 * a + normal(rng);
  return x * (rms / std::sqrt(x.squaredNorm() / static_cast<double>(samples)));
}

control::NonlinearOptions residual_options() {
  control::NonlinearOptions nl;
  nl.window = {.first_lag = -2, .last_lag = 0, .stride = 1};
  nl.points_per_record = 400;
  nl.max_points = 2400;
  nl.svr.C = 10.0;
  nl.svr.epsilon = 0.01;
  return nl;
}

}  // namespace

TEST(ForwardJacobian, IsTheAdjointPairOfItsOwnTranspose) {
  // <J du, w> = <du, J^T w>, with the residual SVR's gradients and secants in J.
  const Eigen::Index L = 300;
  SaturatingRig rig;
  control::TrainingSet training(residual_options());
  const Eigen::MatrixXd u = smooth_noise(L, 1.0, 1);
  control::add_forward_record(training, forward_fir(), history(u), rig.play(history(u)), false);
  const control::NonlinearPart g = training.train();
  const sysid::InverseFir h = forward_fir();
  control::ForwardJacobian J(h, u, &g);
  J.add_secants({smooth_noise(L, 0.1, 2)}, {smooth_noise(L, 0.1, 3)});
  const Eigen::MatrixXd du = smooth_noise(L, 1.0, 4), w = smooth_noise(L, 1.0, 5);
  EXPECT_NEAR(J.apply(du).cwiseProduct(w).sum(), du.cwiseProduct(J.apply_transpose(w)).sum(), 1e-9 * du.norm() * w.norm());
  // The secant holds exactly.
  const Eigen::MatrixXd su = smooth_noise(L, 0.1, 6), sy = smooth_noise(L, 0.2, 7);
  control::ForwardJacobian K(h, u, nullptr);
  K.add_secants({su}, {sy});
  EXPECT_TRUE(K.apply(su).isApprox(sy, 1e-6));
  // And per time segment: the secant still holds, and J stays an adjoint pair.
  control::ForwardJacobian S(h, u, &g);
  S.add_secants({su, smooth_noise(L, 0.1, 8)}, {sy, smooth_noise(L, 0.2, 9)}, 70);
  EXPECT_TRUE(S.apply(su).isApprox(sy, 1e-6));
  EXPECT_NEAR(S.apply(du).cwiseProduct(w).sum(), du.cwiseProduct(S.apply_transpose(w)).sum(), 1e-9 * du.norm() * w.norm());
  // Without the SVR and secants it is H: J du = h * du.
  control::ForwardJacobian plain(h, u, nullptr);
  EXPECT_TRUE(plain.apply(du).isApprox(convolve(du), 1e-9));
}

TEST(GaussNewtonForward, ConvergesWhereLinearIterationCrawlsOnASaturatingRig) {
  const Eigen::Index L = 600;
  SaturatingRig truth;
  const TimeHistory desired = truth.play(history(smooth_noise(L, 2.0, 11)));  // reachable: m = 0 exists

  control::IterationOptions opt;
  opt.max_iterations = 6;
  opt.tau = 1e-3;
  auto inverse = [](const TimeHistory& e) { return history(deconvolve(e.data())); };

  SaturatingRig linear_rig;
  control::LinearIteration linear(inverse);
  const auto lin = control::iterate(linear_rig, linear, desired, opt);

  SaturatingRig gn_rig;
  control::GaussNewtonOptions g;
  g.lambda = 1e-4;
  control::GaussNewtonForward gn(forward_fir(), inverse, control::TrainingSet(residual_options()), g);
  const auto res = control::iterate(gn_rig, gn, desired, opt);
  EXPECT_EQ(res.strategy, "gauss-newton");

  const double lin_best = lin.best_step().max_error_ratio(), gn_best = res.best_step().max_error_ratio();
  // The same first drive, then the composite Jacobian pays.
  EXPECT_DOUBLE_EQ(lin.steps.front().max_error_ratio(), res.steps.front().max_error_ratio());
  EXPECT_GT(lin_best, 0.03) << "linear iteration must crawl here, or the test proves nothing";
  EXPECT_LT(gn_best, 0.25 * lin_best) << "linear " << lin_best << ", gauss-newton " << gn_best;
  for (const auto& s : res.steps) std::printf("  iter %d  linear %.4f  gauss-newton %.4f\n", s.iteration,
                                              lin.steps.size() > static_cast<std::size_t>(s.iteration) ? lin.steps[static_cast<std::size_t>(s.iteration)].max_error_ratio() : -1.0,
                                              s.max_error_ratio());

  // H alone (no residual model) is the linear forward solve and crawls like linear iteration.
  SaturatingRig plain_rig;
  g.residual_model = false;
  control::GaussNewtonForward plain(forward_fir(), inverse, control::TrainingSet(residual_options()), g);
  const auto pl = control::iterate(plain_rig, plain, desired, opt);
  EXPECT_GT(pl.best_step().max_error_ratio(), 2.0 * gn_best);
}

TEST(GaussNewtonForward, RefusesAWindowThatReadsTheDriveAheadAndBadOptions) {
  control::NonlinearOptions nl = residual_options();
  nl.window = {.first_lag = -2, .last_lag = 2, .stride = 1};
  EXPECT_THROW((void)control::GaussNewtonForward(forward_fir(), {}, control::TrainingSet(nl)), std::invalid_argument);
  EXPECT_THROW((void)control::GaussNewtonForward(sysid::InverseFir(-1, {Eigen::MatrixXd::Ones(1, 1), Eigen::MatrixXd::Ones(1, 1)}, kRate), {},
                                           control::TrainingSet(residual_options())),
               std::invalid_argument);
  control::GaussNewtonOptions bad;
  bad.damping_order = 2;
  EXPECT_THROW((void)control::GaussNewtonForward(forward_fir(), {}, control::TrainingSet(residual_options()), bad), std::invalid_argument);
  bad = {};
  bad.lambda = 0.0;
  EXPECT_THROW((void)control::GaussNewtonForward(forward_fir(), {}, control::TrainingSet(residual_options()), bad), std::invalid_argument);
}
