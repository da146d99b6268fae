#include "rigdrive/control/composite.hpp"
#include "rigdrive/control/iteration.hpp"
#include "rigdrive/control/iteration_gain.hpp"
#include "rigdrive/signal/excitation.hpp"
#include "rigdrive/signal/metrics.hpp"

#include <Eigen/LU>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

using namespace rigdrive;
using signal::TimeHistory;

namespace {

constexpr double fs = 204.8;

Eigen::MatrixXd noise(Eigen::Index samples, Eigen::Index channels, std::uint64_t seed) {
  signal::ExcitationSpec s;
  s.channels = channels;
  s.duration_s = static_cast<double>(samples) / fs;
  s.f_low_hz = 0.5;
  s.f_high_hz = 60.0;
  s.seed = seed;
  s.start_level = s.end_level = 1.0;
  return signal::generate_excitation(s).data();
}

control::GainSchedule three_bands_one_second() {
  control::GainSchedule g;
  g.band_edges_hz = {4.0, 12.0};
  g.segment_s = 1.0;
  return g;
}

// A 2x2 rig whose channel 0 answers `gain0` times what the inverse below expects: y = diag(gain0, 1) G c(k-1).
class MismatchedRig : public control::Rig {
 public:
  explicit MismatchedRig(double gain0) : gain0_(gain0) {}
  Eigen::Matrix2d G{{1.0, 0.3}, {-0.2, 0.9}};
  TimeHistory play(const TimeHistory& drive) override {
    TimeHistory r(signal::numbered_channels(2, "m/s^2", "ACC"), drive.sample_rate(), drive.samples());
    for (Eigen::Index k = 1; k < drive.samples(); ++k) {
      Eigen::Vector2d y = G * drive.data().row(k - 1).transpose();
      y[0] *= gain0_;
      r.data().row(k) = y.transpose();
    }
    return r;
  }
  Eigen::Index drive_channels() const override { return 2; }
  Eigen::Index response_channels() const override { return 2; }
  double sample_rate() const override { return fs; }
  std::string describe() const override { return "2x2 rig, channel 0 too stiff for its inverse"; }
  // G^-1 with the one-sample advance: exact but for channel 0's gain.
  control::InverseFn inverse() const {
    const Eigen::Matrix2d ginv = G.inverse();
    return [ginv](const TimeHistory& response) {
      TimeHistory d(signal::numbered_channels(2, "m", "DRIVE"), response.sample_rate(), response.samples());
      for (Eigen::Index k = 0; k + 1 < response.samples(); ++k) {
        d.data().row(k) = (ginv * response.data().row(k + 1).transpose()).transpose();
      }
      return d;
    };
  }

 private:
  double gain0_;
};

// Linear iteration from a zero drive, so that an exact inverse still has iterations to make.
class FromRest : public control::LinearIteration {
 public:
  using control::LinearIteration::LinearIteration;
  TimeHistory first_drive(const TimeHistory& desired) override {
    return TimeHistory(signal::numbered_channels(2, "m", "DRIVE"), desired.sample_rate(), desired.samples());
  }
};

TimeHistory target() {
  signal::ExcitationSpec s;
  s.duration_s = 20.0;
  s.f_low_hz = 1.0;
  s.f_high_hz = 30.0;
  s.seed = 5;
  s.start_level = s.end_level = 1.0;
  s.unit = "m/s^2";
  return signal::generate_excitation(s);
}

}  // namespace

TEST(IterationGain, WithEveryGainAtOneTheGainedErrorIsTheError) {
  control::GainSchedule g = three_bands_one_second();
  g.initial = 1.0;
  const Eigen::MatrixXd e = noise(4096, 3, 7);
  const control::IterationGain gain(g, e.rows(), e.cols(), fs);
  EXPECT_EQ(gain.bands(), 3);
  EXPECT_GT(gain.segments(), 30);
  EXPECT_LT((gain.gained(e) - e).cwiseAbs().maxCoeff(), 1e-9 * e.cwiseAbs().maxCoeff());
}

TEST(IterationGain, ACellsGainScalesOnlyItsBandAndTime) {
  control::GainSchedule g = three_bands_one_second();
  g.initial = 1.0;
  g.min = 1e-3;
  const Eigen::MatrixXd e = noise(4096, 2, 9);
  control::IterationGain gain(g, e.rows(), e.cols(), fs);
  // Shrink every cell of channel 1 only (its error "grew"), keep channel 0.
  Eigen::MatrixXd before = Eigen::MatrixXd::Ones(gain.gains().rows(), 2), after = before;
  after.col(1).setConstant(2.0);
  gain.update(before, after, true);
  EXPECT_TRUE((gain.gains().col(0).array() == 1.0).all());
  EXPECT_TRUE((gain.gains().col(1).array() == 0.5).all());
  const Eigen::MatrixXd out = gain.gained(e);
  EXPECT_LT((out.col(0) - e.col(0)).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT((out.col(1) - 0.5 * e.col(1)).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(IterationGain, CellRmsIsTheWindowedRmsOfEachBand) {
  control::GainSchedule g;  // one band, one segment: the plain RMS
  const Eigen::MatrixXd x = noise(2048, 2, 3);
  const control::IterationGain whole(g, x.rows(), x.cols(), fs);
  const Eigen::MatrixXd cells = whole.cell_rms(x);
  ASSERT_EQ(cells.rows(), 1);
  for (Eigen::Index c = 0; c < 2; ++c) EXPECT_NEAR(cells(0, c), std::sqrt(x.col(c).squaredNorm() / 2048.0), 1e-12);
  // Segments: a burst in the last second shows only in the cells that cover it.
  control::GainSchedule s;
  s.segment_s = 1.0;
  Eigen::MatrixXd burst = Eigen::MatrixXd::Zero(2048, 1);
  burst.bottomRows(205).setConstant(1.0);
  const control::IterationGain timed(s, burst.rows(), 1, fs);
  const Eigen::MatrixXd c = timed.cell_rms(burst);
  EXPECT_EQ(c(0, 0), 0.0);
  EXPECT_GT(c(c.rows() - 1, 0), 0.5);
}

TEST(IterationGain, AKeptPlayGrowsTheCellsThatFellAndARejectedOneShrinksAll) {
  control::GainSchedule g;
  g.initial = 0.5;
  g.grow = 1.5;
  g.max = 0.6;
  control::IterationGain gain(g, 100, 2, fs);
  Eigen::MatrixXd before(1, 2), after(1, 2);
  before << 1.0, 1.0;
  after << 0.5, 2.0;
  gain.update(before, after, true);
  EXPECT_DOUBLE_EQ(gain.gains()(0, 0), 0.6);   // grew, capped at max
  EXPECT_DOUBLE_EQ(gain.gains()(0, 1), 0.25);  // its error grew
  gain.update(before, after, false);
  EXPECT_DOUBLE_EQ(gain.gains()(0, 0), 0.3);
  EXPECT_DOUBLE_EQ(gain.gains()(0, 1), 0.125);
}

TEST(IterationGain, RefusesBandsThatDoNotRiseOrLeaveTheRate) {
  control::GainSchedule g;
  g.band_edges_hz = {10.0, 10.5};
  EXPECT_THROW(control::IterationGain(g, 100, 1, fs), std::invalid_argument);
  g.band_edges_hz = {120.0};
  EXPECT_THROW(control::IterationGain(g, 100, 1, fs), std::invalid_argument);
  g.band_edges_hz = {};
  g.initial = 0.0;
  EXPECT_THROW(control::IterationGain(g, 100, 1, fs), std::invalid_argument);
}

// Channel 0 answers 2.6 times what its inverse expects: a full step overshoots it (error factor
// 1 - 2.6 = -1.6, growing), and one step size for the whole drive halves channel 1 with it. The
// gain schedule shrinks channel 0's gain until it contracts and keeps channel 1's.
TEST(IterationWithGains, ConvergesWhereOneChannelsFullStepOvershoots) {
  const TimeHistory a = target();
  control::IterationOptions full;
  full.max_iterations = 12;
  full.tau = 0.01;
  MismatchedRig rig(2.6);
  control::LinearIteration plain(rig.inverse());
  const auto without = control::iterate(rig, plain, a, full);

  control::IterationOptions gained = full;
  gained.gain.emplace();
  gained.gain->band_edges_hz = {8.0};
  gained.gain->segment_s = 2.0;
  control::LinearIteration strategy(rig.inverse());
  const auto with = control::iterate(rig, strategy, a, gained);
  EXPECT_TRUE(with.converged) << with.stop_reason << ", best " << with.best_step().max_error_ratio();
  EXPECT_LT(with.best_step().max_error_ratio(), without.best_step().max_error_ratio());
  // Every kept play lowered max m_i below the play it was corrected from, and a rejected one says so.
  double base = with.steps.front().max_error_ratio();
  for (std::size_t i = 1; i < with.steps.size(); ++i) {
    if (!with.steps[i].accepted) {
      EXPECT_NE(with.steps[i].note.find("kept the previous drive"), std::string::npos);
      continue;
    }
    EXPECT_LT(with.steps[i].max_error_ratio(), base) << "iteration " << i;
    base = with.steps[i].max_error_ratio();
  }
}

TEST(IterationWithGains, OnAnExactInverseItConvergesAsTheGainGrows) {
  const TimeHistory a = target();
  MismatchedRig rig(1.0);
  FromRest strategy(rig.inverse());
  control::IterationOptions opt;
  opt.max_iterations = 10;
  opt.tau = 0.01;
  opt.gain.emplace();  // initial 0.5: the first correction halves the error
  std::vector<double> m;
  const auto result = control::iterate(rig, strategy, a, opt, [&](const control::IterationStep& s) { m.push_back(s.max_error_ratio()); });
  EXPECT_TRUE(result.converged);
  ASSERT_GE(m.size(), 3u);
  EXPECT_NEAR(m[0], 1.0, 1e-12);  // nothing played yet: the whole desired response is error
  EXPECT_NEAR(m[1] / m[0], 0.5, 0.02);
  // The gain grows (0.65 next), so the second correction removes more than half of what is left.
  EXPECT_LT(m[2] / m[1], 0.4);
  // Every step records the time the strategy took to compute it.
  for (const auto& s : result.steps) EXPECT_GE(s.seconds_computing, 0.0);
}

TEST(TrainingRows, AFocusTakesTheLargestResidualsAndTheRestEvenly) {
  Eigen::MatrixXd residual = Eigen::MatrixXd::Constant(1000, 2, 0.01);
  residual(137, 0) = 5.0;   // events: a tire leaving its pad
  residual(512, 1) = -4.0;  // channel 1 counts as much as channel 0 relative to its RMS
  residual(901, 0) = 3.0;
  const auto even = control::training_rows(residual, 10, 0.0);
  ASSERT_EQ(even.size(), 10u);
  for (std::size_t i = 0; i < even.size(); ++i) EXPECT_EQ(even[i], static_cast<Eigen::Index>(100 * i + 50));
  const auto focused = control::training_rows(residual, 10, 0.3);
  ASSERT_EQ(focused.size(), 10u);
  EXPECT_TRUE(std::is_sorted(focused.begin(), focused.end()));
  for (Eigen::Index k : {137, 512, 901}) EXPECT_NE(std::find(focused.begin(), focused.end(), k), focused.end()) << k;
  // Seven evenly spaced, every 1000 / 7 samples.
  EXPECT_EQ(std::count_if(focused.begin(), focused.end(), [](Eigen::Index k) { return k == 71 || k == 213 || k == 356; }), 3);
}
