// Stretch passes on short plays (control/stretch_newton.hpp), on a rig whose gain collapses at one
// event: y = h * tanh(u), driven small everywhere but for one large bump, so that only there is
// the rig far from linear. Linear iteration with the exact small-signal inverse crawls at the
// bump; the pass measures the rig's own tangent there by short plays and gets far below it in
// the same number of full plays. Below its trigger the strategy is the whole-record one play for
// play (on a record mild from its first play, linear iteration); every short play goes through
// the rig, from the hold position, and is counted; a refused short play ends the pass and the
// iteration goes on.

#include "rigdrive/control/iteration.hpp"
#include "rigdrive/control/stretch_newton.hpp"
#include "rigdrive/control/worst_stretch.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>
#include <string>
#include <thread>
#include <vector>

using namespace rigdrive;
using signal::TimeHistory;

namespace {

constexpr double kRate = 100.0;
constexpr Eigen::Index kSamples = 800;  // 8 s
const std::vector<double> kTaps{1.0, 0.5, 0.25};  // h, causal with a short memory

TimeHistory history(Eigen::MatrixXd x) {
  std::vector<signal::ChannelInfo> ch(static_cast<std::size_t>(x.cols()), {"CH", "m"});
  return TimeHistory(std::move(ch), kRate, std::move(x));
}

Eigen::MatrixXd convolve(const Eigen::MatrixXd& v) {
  Eigen::MatrixXd y = Eigen::MatrixXd::Zero(v.rows(), 1);
  for (Eigen::Index k = 0; k < v.rows(); ++k) {
    for (std::size_t i = 0; i < kTaps.size() && static_cast<Eigen::Index>(i) <= k; ++i) y(k, 0) += kTaps[i] * v(k - static_cast<Eigen::Index>(i), 0);
  }
  return y;
}

// h's exact inverse: the small-signal Hinv.
TimeHistory deconvolve(const TimeHistory& y) {
  Eigen::MatrixXd u(y.samples(), 1);
  for (Eigen::Index k = 0; k < y.samples(); ++k) {
    double v = y(k, 0);
    for (std::size_t i = 1; i < kTaps.size() && static_cast<Eigen::Index>(i) <= k; ++i) v -= kTaps[i] * u(k - static_cast<Eigen::Index>(i), 0);
    u(k, 0) = v;
  }
  return history(u);
}

// y = h * tanh(u); keeps every drive it was given. `refuse_short`: a drive shorter than the
// record is refused (DriveRefused) and not played, as a rig's check would.
class SaturatingRig final : public control::Rig {
 public:
  TimeHistory play(const TimeHistory& drive) override {
    if (refuse_short && drive.samples() < kSamples) throw control::DriveRefused("short drives are not allowed here");
    if (short_play_delay.count() > 0 && drive.samples() < kSamples) std::this_thread::sleep_for(short_play_delay);
    drives.push_back(drive);
    return history(convolve(drive.data().array().tanh().matrix()));
  }
  Eigen::Index drive_channels() const override { return 1; }
  Eigen::Index response_channels() const override { return 1; }
  double sample_rate() const override { return kRate; }
  std::string describe() const override { return "h * tanh(u)"; }
  int short_plays() const {
    int n = 0;
    for (const auto& d : drives) n += d.samples() < kSamples ? 1 : 0;
    return n;
  }
  std::vector<TimeHistory> drives;
  bool refuse_short = false;
  std::chrono::milliseconds short_play_delay{0};  // a rig takes time to answer
};

// Small smooth noise (tanh nearly linear) and one large bump at 4 s, where the gain collapses.
TimeHistory known_drive() {
  std::mt19937 rng(7);
  std::normal_distribution<double> normal(0.0, 1.0);
  Eigen::MatrixXd u(kSamples, 1);
  double a = 0.0;
  for (Eigen::Index k = 0; k < kSamples; ++k) u(k, 0) = a = 0.8 * a + 0.05 * normal(rng);
  for (Eigen::Index k = 390; k < 420; ++k) u(k, 0) += 2.5 * std::sin(std::numbers::pi * static_cast<double>(k - 390) / 30.0);
  return history(u);
}

control::StretchNewtonOptions options(double tau) {
  control::StretchNewtonOptions o;
  o.tau = tau;
  o.krylov = 15;
  return o;
}

control::IterationOptions loop(int iterations, double tau) {
  control::IterationOptions it;
  it.max_iterations = iterations;
  it.tau = tau;
  return it;
}

std::unique_ptr<control::Strategy> linear() { return std::make_unique<control::LinearIteration>(deconvolve); }

double best_within(const control::IterationResult& r, int plays) {
  double best = 1e300;
  for (const auto& s : r.steps) {
    if (s.iteration <= plays) best = std::min(best, s.max_error_ratio());
  }
  return best;
}

}  // namespace

TEST(StretchNewton, WhereTheGainCollapsesAtOneEventItBeatsLinearIterationByFar) {
  SaturatingRig truth;
  const TimeHistory desired = truth.play(known_drive());  // reachable: m = 0 exists
  const double tau = 1e-3;
  // The bump is where the error is: the pass will work there.
  SaturatingRig lin_rig;
  control::LinearIteration lin_strategy(deconvolve);
  const control::IterationResult lin = control::iterate(lin_rig, lin_strategy, desired, loop(10, tau));
  const control::ErrorStretch first = control::worst_stretch(desired, lin.steps.front().response, 0.25, 0.1);
  EXPECT_LE(first.first, 400);
  EXPECT_GE(first.last, 410);

  SaturatingRig rig;
  rig.short_play_delay = std::chrono::milliseconds(2);
  std::vector<std::string> lines;
  control::StretchNewton sn(rig, deconvolve, linear(), {}, options(tau), [&](const std::string& l) { lines.push_back(l); });
  const control::IterationResult res = control::iterate(rig, sn, desired, loop(3, tau));
  const double lin10 = best_within(lin, 10), sn3 = best_within(res, 3);
  std::printf("  best max m_i: linear within 10 full plays %.4g, stretch-newton within 3 %.4g (%d short plays, %.0f s)\n", lin10, sn3,
              sn.short_plays().plays, sn.short_plays().seconds);
  EXPECT_GT(lin10, 0.02) << "linear iteration must crawl at the bump, or the test proves nothing";
  EXPECT_LT(sn3, 0.2 * lin10);
  EXPECT_EQ(res.steps.front().max_error_ratio(), lin.steps.front().max_error_ratio()) << "the same first drive";
  EXPECT_GE(sn.passes(), 1);
  EXPECT_THAT(lines, testing::Contains(testing::HasSubstr("pass 1: the worst stretch")));

  // Every short play went through the rig, counted on the step it was made for, from the hold position.
  int counted = 0;
  double seconds = 0;
  for (const auto& s : res.steps) {
    counted += s.short_plays.plays;
    seconds += s.short_plays.seconds;
  }
  EXPECT_EQ(counted, rig.short_plays());
  EXPECT_EQ(counted, sn.short_plays().plays);
  EXPECT_GT(counted, 0);
  EXPECT_EQ(res.steps.front().short_plays.plays, 0) << "no short play before the first drive";
  double played = 0;
  for (const auto& d : rig.drives) {
    if (d.samples() >= kSamples) continue;
    played += d.duration();
    EXPECT_EQ(d(0, 0), 0.0) << "a short play starts at the hold position";
  }
  EXPECT_NEAR(seconds, played, 1e-9);
  // The time the rig took to answer them is counted apart from the strategy's computation.
  const control::IterationStep& passed = res.steps[1];
  ASSERT_GT(passed.short_plays.plays, 0);
  EXPECT_GE(passed.short_plays.wall_seconds, 0.002 * passed.short_plays.plays);
  EXPECT_LT(passed.seconds_computing, passed.short_plays.wall_seconds);
  EXPECT_EQ(static_cast<int>(rig.drives.size()) - counted, static_cast<int>(res.steps.size())) << "the rest are the full plays";
}

// Below the trigger on the first play (a mild record): linear iteration's steps with
// mild_linear, else the whole-record strategy's (here linear iteration at half gain), play for play.
void expect_play_for_play(bool mild_linear, control::Strategy& reference) {
  SaturatingRig truth;
  const TimeHistory desired = truth.play(known_drive());
  const double tau = 1e-3;
  control::StretchNewtonOptions o = options(tau);
  o.above_tau = 1e9;  // never above it
  o.mild_linear = mild_linear;
  SaturatingRig rig, ref_rig;
  control::StretchNewton sn(rig, deconvolve, std::make_unique<control::LinearIteration>(deconvolve, Eigen::VectorXd::Constant(1, 0.5)), {}, o);
  const auto res = control::iterate(rig, sn, desired, loop(4, tau));
  const auto ref = control::iterate(ref_rig, reference, desired, loop(4, tau));
  ASSERT_EQ(res.steps.size(), ref.steps.size());
  for (std::size_t i = 0; i < res.steps.size(); ++i) {
    EXPECT_EQ(res.steps[i].max_error_ratio(), ref.steps[i].max_error_ratio()) << "play " << i;
    EXPECT_EQ(res.steps[i].short_plays.plays, 0);
  }
  EXPECT_EQ(rig.short_plays(), 0);
  EXPECT_EQ(sn.passes(), 0);
}

TEST(StretchNewton, OnAMildRecordItIsLinearIterationPlayForPlay) {
  control::LinearIteration linear_iteration(deconvolve);
  expect_play_for_play(true, linear_iteration);
}

TEST(StretchNewton, BelowItsTriggerItIsTheWholeRecordStrategyPlayForPlay) {
  control::LinearIteration half_gain(deconvolve, Eigen::VectorXd::Constant(1, 0.5));
  expect_play_for_play(false, half_gain);
  // And the two differ here, or the tests prove nothing.
  SaturatingRig truth, a, b;
  const TimeHistory desired = truth.play(known_drive());
  control::LinearIteration full(deconvolve), half(deconvolve, Eigen::VectorXd::Constant(1, 0.5));
  EXPECT_NE(control::iterate(a, full, desired, loop(2, 1e-3)).steps[1].max_error_ratio(),
            control::iterate(b, half, desired, loop(2, 1e-3)).steps[1].max_error_ratio());
}

TEST(StretchNewton, ARefusedShortPlayEndsThePassAndTheIterationGoesOn) {
  SaturatingRig truth;
  const TimeHistory desired = truth.play(known_drive());
  const double tau = 1e-3;
  SaturatingRig rig, lin_rig;
  rig.refuse_short = true;
  std::vector<std::string> lines;
  control::StretchNewton sn(rig, deconvolve, linear(), {}, options(tau), [&](const std::string& l) { lines.push_back(l); });
  control::LinearIteration lin_strategy(deconvolve);
  const auto res = control::iterate(rig, sn, desired, loop(3, tau));
  const auto lin = control::iterate(lin_rig, lin_strategy, desired, loop(3, tau));
  EXPECT_THAT(lines, testing::Contains(testing::HasSubstr("a short play was refused, the pass ends here: short drives are not allowed here")));
  // Nothing was played short, so every step is linear iteration's.
  ASSERT_EQ(res.steps.size(), lin.steps.size());
  for (std::size_t i = 0; i < res.steps.size(); ++i) EXPECT_EQ(res.steps[i].max_error_ratio(), lin.steps[i].max_error_ratio());
  EXPECT_EQ(sn.short_plays().plays, 0);
}

TEST(StretchNewton, APassOverTwoStretchesReachesBothEvents) {
  // Two bumps far apart: a pass over one stretch corrects one of them, a pass over two both.
  TimeHistory two_bumps = known_drive();
  for (Eigen::Index k = 150; k < 180; ++k) two_bumps(k, 0) += 2.5 * std::sin(std::numbers::pi * static_cast<double>(k - 150) / 30.0);
  SaturatingRig truth;
  const TimeHistory desired = truth.play(two_bumps);
  const double tau = 1e-3;
  auto after_one_play = [&](int stretches, std::vector<std::string>& lines) {
    SaturatingRig rig;
    control::StretchNewtonOptions o = options(tau);
    o.stretches = o.first_stretches = stretches;
    o.gap_s = 1.0;  // the bumps are 2.4 s apart
    control::StretchNewton sn(rig, deconvolve, linear(), {}, o, [&](const std::string& l) { lines.push_back(l); });
    return control::iterate(rig, sn, desired, loop(1, tau)).best_step().max_error_ratio();
  };
  std::vector<std::string> one_lines, two_lines;
  const double one = after_one_play(1, one_lines), two = after_one_play(2, two_lines);
  std::printf("  max m_i after one play: one stretch a pass %.4g, two %.4g\n", one, two);
  EXPECT_THAT(two_lines, testing::Contains(testing::HasSubstr("pass 1: the worst stretches ")));
  EXPECT_THAT(one_lines, testing::Contains(testing::HasSubstr("pass 1: the worst stretch ")));
  EXPECT_LT(two, 0.5 * one);
}

TEST(StretchNewton, RefusesOptionsOutOfRange) {
  SaturatingRig rig;
  auto make = [&](auto change) {
    control::StretchNewtonOptions o = options(1e-3);
    change(o);
    return control::StretchNewton(rig, deconvolve, linear(), {}, o);
  };
  EXPECT_THROW((void)make([](auto& o) { o.tau = 0; }), std::invalid_argument);
  EXPECT_THROW((void)make([](auto& o) { o.between = 0; }), std::invalid_argument);
  EXPECT_THROW((void)make([](auto& o) { o.ramp_s = 0; }), std::invalid_argument);
  EXPECT_THROW((void)make([](auto& o) { o.krylov = 0; }), std::invalid_argument);
  EXPECT_THROW((void)make([](auto& o) { o.probe_step = 1.5; }), std::invalid_argument);
  EXPECT_THROW((void)make([](auto& o) { o.share = 1.0; }), std::invalid_argument);
  EXPECT_THROW((void)control::StretchNewton(rig, deconvolve, nullptr, {}, options(1e-3)), std::invalid_argument);
}
