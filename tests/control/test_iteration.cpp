#include "rigdrive/control/iteration.hpp"
#include "rigdrive/signal/excitation.hpp"
#include "rigdrive/signal/metrics.hpp"

#include <Eigen/LU>
#include <gtest/gtest.h>

using namespace rigdrive;
using signal::TimeHistory;

namespace {

// A linear 2x2 rig: y(k) = G (c(k-1) + 0.3 c(k-2)), one sample of transport delay as PROTOCOL.md.
class FirRig : public control::Rig {
 public:
  Eigen::Matrix2d G{{1.0, 0.4}, {-0.2, 0.8}};
  int plays = 0;
  TimeHistory play(const TimeHistory& drive) override {
    ++plays;
    TimeHistory r(signal::numbered_channels(2, "m/s^2", "ACC"), drive.sample_rate(), drive.samples());
    for (Eigen::Index k = 1; k < drive.samples(); ++k) {
      Eigen::Vector2d c = drive.data().row(k - 1).transpose();
      if (k >= 2) c += 0.3 * drive.data().row(k - 2).transpose();
      r.data().row(k) = (G * c).transpose();
    }
    return r;
  }
  Eigen::Index drive_channels() const override { return 2; }
  Eigen::Index response_channels() const override { return 2; }
  double sample_rate() const override { return 204.8; }
  std::string describe() const override { return "2x2 FIR test rig"; }
};

// An approximate inverse: G^-1 / 1.3 with a one-sample advance.
control::InverseFn approximate_inverse(const FirRig& rig, double gain = 1.0) {
  const Eigen::Matrix2d ginv = rig.G.inverse() * (gain / 1.3);
  return [ginv](const TimeHistory& response) {
    TimeHistory d(signal::numbered_channels(2, "m", "DRIVE"), response.sample_rate(), response.samples());
    for (Eigen::Index k = 0; k + 1 < response.samples(); ++k) {
      d.data().row(k) = (ginv * response.data().row(k + 1).transpose()).transpose();
    }
    return d;
  };
}

TimeHistory target(std::uint64_t seed = 5) {
  signal::ExcitationSpec s;
  s.duration_s = 20.0;
  s.f_low_hz = 1.0;
  s.f_high_hz = 30.0;
  s.seed = seed;
  s.start_level = s.end_level = 1.0;
  s.unit = "m/s^2";
  return signal::generate_excitation(s);
}

}  // namespace

TEST(LinearIteration, ConvergesOnALinearRigAndErrorFalls) {
  FirRig rig;
  control::LinearIteration strategy(approximate_inverse(rig));
  control::IterationOptions opt;
  opt.tau = 0.01;
  opt.max_iterations = 20;
  const TimeHistory a = target();
  std::vector<double> seen;
  const auto result = control::iterate(rig, strategy, a, opt, [&](const control::IterationStep& s) { seen.push_back(s.max_error_ratio()); });
  EXPECT_TRUE(result.converged) << result.stop_reason;
  EXPECT_LE(result.best_step().max_error_ratio(), 0.01);
  ASSERT_GE(seen.size(), 3u);
  for (std::size_t i = 1; i < seen.size(); ++i) EXPECT_LT(seen[i], seen[i - 1]) << "iteration " << i;
  EXPECT_EQ(rig.plays, static_cast<int>(result.steps.size()));
  // The result is the best drive: replaying it reproduces its error.
  EXPECT_NEAR(signal::rms_error_ratio(a, rig.play(result.best_step().drive)).maxCoeff(), result.best_step().max_error_ratio(), 1e-12);
}

TEST(LinearIteration, DivergenceRestoresTheBestDriveAndHalvesTheStep) {
  FirRig rig;
  control::LinearIteration strategy(approximate_inverse(rig, 3.5));  // far too much gain: overshoots
  control::IterationOptions opt;
  opt.max_iterations = 8;
  const auto result = control::iterate(rig, strategy, target(), opt);
  bool restored = false;
  for (const auto& s : result.steps) {
    if (!s.accepted) {
      restored = true;
      EXPECT_NE(s.note.find("kept the previous drive"), std::string::npos);
    }
  }
  EXPECT_TRUE(restored);
  // Never worse than the best kept drive, and the best is an accepted one.
  EXPECT_TRUE(result.best_step().accepted);
  for (const auto& s : result.steps) {
    if (s.accepted) {
      EXPECT_GE(s.max_error_ratio(), result.best_step().max_error_ratio());
    }
  }
  // With the step halved the iteration still improves on the first drive.
  EXPECT_LT(result.best_step().max_error_ratio(), result.steps.front().max_error_ratio());
}

TEST(LinearIteration, CorrectionsStayInsideTheControlBand) {
  FirRig rig;
  control::LinearIteration strategy(approximate_inverse(rig));
  control::IterationOptions opt;
  opt.max_iterations = 3;
  opt.correction_band = {.f_low_hz = 2.0, .f_high_hz = 20.0, .transition_hz = 0.5};
  TimeHistory a = target();
  a.data().col(0).array() += 0.5;  // a DC offset the band must not chase
  const auto result = control::iterate(rig, strategy, a, opt);
  for (const auto& s : result.steps) {
    EXPECT_LT(std::abs(s.drive.channel(0).mean()), 1e-3) << "iteration " << s.iteration;
  }
}

TEST(LinearIteration, RefusesADriveTheRigCheckRejectsBeforeItPlays) {
  FirRig rig;
  control::LinearIteration strategy(approximate_inverse(rig));
  control::IterationOptions opt;
  opt.check_drive = [](const TimeHistory& d) -> std::optional<std::string> {
    if (d.data().cwiseAbs().maxCoeff() > 0.05) return "stroke limit 0.05 m exceeded";
    return std::nullopt;
  };
  try {
    control::iterate(rig, strategy, target(), opt);
    FAIL() << "the drive was not refused";
  } catch (const control::DriveRefused& e) {
    EXPECT_NE(std::string(e.what()).find("iteration 0: stroke limit"), std::string::npos) << e.what();
  }
  EXPECT_EQ(rig.plays, 0);
}

TEST(LinearIteration, ARefusedDriveAfterTheFirstStopsAtTheBestDriveWhenAskedTo) {
  FirRig rig;
  control::LinearIteration strategy(approximate_inverse(rig, 0.6));
  control::IterationOptions opt;
  opt.max_iterations = 5;
  opt.tau = 1e-6;
  opt.stop_when_refused = true;
  int checked = 0;
  opt.check_drive = [&checked](const TimeHistory&) -> std::optional<std::string> {
    if (++checked == 3) return "velocity limit exceeded";  // the third drive: iteration 2
    return std::nullopt;
  };
  const auto result = control::iterate(rig, strategy, target(), opt);
  ASSERT_EQ(result.steps.size(), 2u) << "the first drive and iteration 1 played, iteration 2 was refused";
  EXPECT_EQ(rig.plays, 2);
  EXPECT_FALSE(result.converged);
  EXPECT_NE(result.refusal.find("iteration 2: velocity limit exceeded"), std::string::npos) << result.refusal;
  EXPECT_NE(result.stop_reason.find("stopped at the best drive so far (iteration 1)"), std::string::npos) << result.stop_reason;
  EXPECT_EQ(result.best_step().iteration, 1);

  // Without stop_when_refused the refusal is thrown, as before.
  opt.stop_when_refused = false;
  checked = 0;
  EXPECT_THROW(control::iterate(rig, strategy, target(), opt), control::DriveRefused);
}
