// The CHOLMOD drive solve against numpy's dense least squares of the same problem, windows
// against the whole record, and its bad-input messages.

#include "limits_test_support.hpp"

#include "rigdrive/limits/drive_solve.hpp"
#include "rigdrive/signal/metrics.hpp"

#include <gtest/gtest.h>

using namespace rigdrive;
using namespace rigdrive::limits;
using namespace rigdrive::limits::testing;

namespace {

struct SolveCase {
  const char* label;
  Eigen::Index m, n, samples;
  int max_lag, order;
  double lambda;
};

class AgainstNumpy : public ::testing::TestWithParam<SolveCase> {};

}  // namespace

TEST_P(AgainstNumpy, SameDriveAndObjective) {
  const SolveCase c = GetParam();
  const ForwardModel model = resonant_rig(c.m, c.n, c.max_lag);
  const signal::TimeHistory target = model.apply(smooth_drive(c.samples, c.n, 204.8, 0.01, 3));
  DriveSolveOptions o;
  o.lambda = c.lambda;
  o.difference_order = c.order;
  const DriveSolution s = solve_drive(model, target, o);
  const Reference ref = python_reference(c.label, model, target, c.lambda, c.order);
  EXPECT_LT(rel_err(s.drive.data(), ref.drive), 1e-7) << c.label;
  EXPECT_NEAR(s.objective, ref.objective, 1e-7 * std::max(1.0, ref.objective)) << c.label;
  EXPECT_EQ(s.windows, 1);
  EXPECT_GT(s.reciprocal_condition, 0.0);
}

INSTANTIATE_TEST_SUITE_P(
    Cases, AgainstNumpy,
    ::testing::Values(SolveCase{"square_first_difference", 2, 2, 150, 20, 1, 1e-3},
                      SolveCase{"non_square_ridge", 3, 2, 120, 25, 0, 1e-2},
                      SolveCase{"single_second_difference", 1, 1, 200, 30, 2, 1e-4},
                      SolveCase{"four_by_four", 4, 4, 60, 12, 1, 1e-3}),
    [](const ::testing::TestParamInfo<SolveCase>& p) { return std::string(p.param.label); });

TEST(DriveSolve, RecoversTheDriveOfAReachableTarget) {
  // A target the model itself produced is met almost exactly: only lambda pulls the drive off.
  const ForwardModel model = resonant_rig(2, 2, 60);
  const signal::TimeHistory truth = smooth_drive(2048, 2, 204.8, 0.02, 5);
  const signal::TimeHistory target = model.apply(truth);
  DriveSolveOptions o;
  o.lambda = 1e-8;
  const DriveSolution s = solve_drive(model, target, o);
  EXPECT_LT(s.predicted_error_ratio.maxCoeff(), 1e-4);
  EXPECT_LT(rel_err(s.drive.data(), truth.data()), 1e-3);
  EXPECT_EQ(s.drive.info(0).name, "ACT1");
  EXPECT_EQ(s.predicted_response.info(1).name, "SPINDLE2");
}

TEST(DriveSolve, WindowsStitchWithoutSeams) {
  const ForwardModel model = resonant_rig(2, 2, 40);
  const signal::TimeHistory target = model.apply(smooth_drive(4096, 2, 204.8, 0.02, 7));
  DriveSolveOptions whole;
  whole.lambda = 1e-3;
  DriveSolveOptions windowed = whole;
  windowed.window_s = 6.0;   // 1229 samples
  windowed.overlap_s = 2.0;  // ten times the FIR's memory
  const DriveSolution a = solve_drive(model, target, whole);
  const DriveSolution b = solve_drive(model, target, windowed);
  EXPECT_GT(b.windows, 3);
  EXPECT_LT(rel_err(b.drive.data(), a.drive.data()), 1e-6);
  EXPECT_NEAR(b.objective, a.objective, 1e-6 * a.objective);
}

TEST(DriveSolve, BadInputIsNamed) {
  const ForwardModel model = resonant_rig(2, 2, 10);
  signal::TimeHistory target = model.apply(smooth_drive(200, 2, 204.8, 0.01, 1));
  target(77, 1) = std::nan("");
  try {
    solve_drive(model, target);
    FAIL() << "NaN accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("SPINDLE2"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("sample 77"), std::string::npos) << e.what();
  }
  target(77, 1) = 0.0;
  DriveSolveOptions o;
  o.difference_order = 3;
  EXPECT_THROW(solve_drive(model, target, o), std::invalid_argument);
  o = {};
  o.lambda = -1.0;
  EXPECT_THROW(solve_drive(model, target, o), std::invalid_argument);
  const signal::TimeHistory wrong_rate(target.channel_infos(), 100.0, target.data());
  EXPECT_THROW(solve_drive(model, wrong_rate), std::invalid_argument);
  const signal::TimeHistory one_channel = target.select_channels({0});
  EXPECT_THROW(solve_drive(model, one_channel), std::invalid_argument);
}

TEST(DriveSolve, AnActuatorThatMovesNothingIsReported) {
  // Actuator 2 has no path to any response: with lambda = 0 its drive is undetermined.
  std::vector<Eigen::MatrixXd> taps(5, Eigen::MatrixXd::Zero(2, 2));
  for (int i = 0; i < 5; ++i) taps[static_cast<std::size_t>(i)].col(0).setConstant(1.0 / (1 + i));
  const ForwardModel model(taps, 204.8);
  const signal::TimeHistory target = model.apply(smooth_drive(100, 2, 204.8, 0.01, 2));
  DriveSolveOptions o;
  o.lambda = 0.0;
  EXPECT_THROW(solve_drive(model, target, o), DriveSolveError);
  o.lambda = 1e-3;
  EXPECT_NO_THROW(solve_drive(model, target, o));
}
