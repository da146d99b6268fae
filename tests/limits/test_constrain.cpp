// The constrained drive: Ipopt against the CHOLMOD solve when no limit binds, against scipy's
// SLSQP on a small case where limits bind, the stitched windows against one window, every
// limit held exactly, and the errors that keep the unconstrained drive.

#include "limits_test_support.hpp"

#include "rigdrive/limits/clip.hpp"
#include "rigdrive/limits/constrain.hpp"

#include <gtest/gtest.h>

using namespace rigdrive;
using namespace rigdrive::limits;
using namespace rigdrive::limits::testing;

namespace {

std::vector<ActuatorLimits> same_limits(Eigen::Index n, double stroke, double velocity, double acceleration) {
  std::vector<ActuatorLimits> out;
  for (Eigen::Index c = 0; c < n; ++c) out.push_back(actuator(stroke, velocity, acceleration, "ACT" + std::to_string(c + 1)));
  return out;
}

double peak(const Eigen::MatrixXd& x) { return x.cwiseAbs().maxCoeff(); }

}  // namespace

TEST(ConstrainDrive, EqualsTheUnconstrainedSolveWhenNoLimitBinds) {
  const ForwardModel model = resonant_rig(2, 2, 30);
  const signal::TimeHistory target = model.apply(smooth_drive(600, 2, 204.8, 0.01, 4));
  ConstrainOptions o;
  o.solve.lambda = 1e-3;
  o.skip_when_feasible = false;  // run Ipopt although the drive is already feasible
  o.window_s = 0.0;
  const ConstrainedDrive c = constrain_drive(model, target, same_limits(2, 1.0, 100.0, 1e5), o);
  ASSERT_TRUE(c.optimizer_ran);
  EXPECT_GT(c.iterations, 0);
  EXPECT_LT(rel_err(c.drive.data(), c.unconstrained.drive.data()), 1e-6);
  EXPECT_NEAR(c.objective, c.unconstrained.objective, 1e-8 * c.unconstrained.objective + 1e-12);
  // And without forcing it, Ipopt is not needed at all.
  o.skip_when_feasible = true;
  const ConstrainedDrive d = constrain_drive(model, target, same_limits(2, 1.0, 100.0, 1e5), o);
  EXPECT_FALSE(d.optimizer_ran);
  EXPECT_EQ(d.drive.data(), d.unconstrained.drive.data());
}

TEST(ConstrainDrive, AgreesWithScipyWhereLimitsBind) {
  const ForwardModel model = resonant_rig(2, 2, 12);
  const signal::TimeHistory target = model.apply(smooth_drive(60, 2, 204.8, 0.02, 8));
  ConstrainOptions o;
  o.solve.lambda = 1e-3;
  o.window_s = 0.0;
  o.margin = 0.0;  // the same limits as the reference: compare optima, not margins
  o.tolerance = 1e-10;
  const DriveSolution free = solve_drive(model, target, o.solve);
  // Stroke at 60 % of the free drive's peak, velocity and acceleration binding too.
  const double stroke = 0.6 * peak(free.drive.data());
  const std::vector<ActuatorLimits> limits = same_limits(2, stroke, 0.3, 80.0);
  ConstrainedDrive c;
  try {
    c = constrain_drive(model, target, limits, o);
  } catch (const LimitsError& e) {
    // margin 0 lets the interior point touch the limit within its tolerance: compare anyway.
    FAIL() << e.what();
  }
  const Reference ref = python_reference("constrained", model, target, o.solve.lambda, 1, limits);
  std::printf("constrained objective: Ipopt %.10g, scipy SLSQP %.10g (unconstrained %.10g)\n", c.objective,
              ref.objective, free.objective);
  EXPECT_NEAR(c.objective, ref.objective, 1e-5 * ref.objective);
  EXPECT_LT(rel_err(c.drive.data(), ref.drive), 1e-2);
  EXPECT_GT(c.objective, free.objective * 1.01);  // the limits cost something: they do bind
}

TEST(ConstrainDrive, WindowsHoldEveryLimitAcrossSeams) {
  const ForwardModel model = resonant_rig(2, 2, 20);
  const signal::TimeHistory target = model.apply(smooth_drive(1200, 2, 204.8, 0.03, 9));
  ConstrainOptions o;
  o.solve.lambda = 1e-3;
  const DriveSolution free = solve_drive(model, target, o.solve);
  const std::vector<ActuatorLimits> limits = same_limits(2, 0.5 * peak(free.drive.data()), 0.2, 30.0);
  ConstrainOptions one = o;
  one.window_s = 0.0;
  ConstrainOptions windows = o;
  windows.window_s = 2.0;
  windows.overlap_s = 0.8;
  const ConstrainedDrive a = constrain_drive(model, target, limits, one);
  const ConstrainedDrive b = constrain_drive(model, target, limits, windows);
  EXPECT_EQ(a.windows, 1);
  EXPECT_GE(b.windows, 4);
  EXPECT_TRUE(within_limits(a.drive, limits));
  EXPECT_TRUE(within_limits(b.drive, limits));
  for (const LimitUse& u : b.use) EXPECT_LE(u.worst(), 1.0) << describe(b.use);
  // Stitched drive close to the one-window optimum, so no seam cost it anything noticeable (the
  // drives differ by a few per cent where the limits bind: the optimum is flat there).
  EXPECT_LT(rel_err(b.drive.data(), a.drive.data()), 5e-2);
  EXPECT_NEAR(b.objective, a.objective, 2e-3 * a.objective);
  std::printf("one window: objective %.6g, %d Ipopt iterations, %.2f s; %d windows: %.6g, %d iterations, %.2f s\n",
              a.objective, a.iterations, a.seconds, b.windows, b.objective, b.iterations, b.seconds);
}

TEST(ConstrainDrive, HoldOutsideTheStrokeIsInfeasible) {
  const ForwardModel model = resonant_rig(2, 2, 10);
  const signal::TimeHistory target = model.apply(smooth_drive(200, 2, 204.8, 0.01, 1));
  std::vector<ActuatorLimits> limits = same_limits(2, 0.01, 1.0, 100.0);
  limits[1].stroke_min_m = 0.02;  // the rig rests at 0 and could never start a run
  limits[1].stroke_max_m = 0.05;
  try {
    constrain_drive(model, target, limits);
    FAIL() << "infeasible limits accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("infeasible"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("ACT2"), std::string::npos) << e.what();
  }
}

TEST(ConstrainDrive, NonConvergenceKeepsTheUnconstrainedDrive) {
  const ForwardModel model = resonant_rig(2, 2, 20);
  const signal::TimeHistory target = model.apply(smooth_drive(400, 2, 204.8, 0.03, 2));
  ConstrainOptions o;
  o.max_iterations = 2;
  const DriveSolution free = solve_drive(model, target, o.solve);
  try {
    constrain_drive(model, target, same_limits(2, 0.3 * peak(free.drive.data()), 1.0, 100.0), o);
    FAIL() << "two iterations were enough?";
  } catch (const LimitsError& e) {
    EXPECT_EQ(e.kind(), LimitsError::Kind::not_converged);
    EXPECT_NE(std::string(e.what()).find("did not converge"), std::string::npos) << e.what();
    EXPECT_EQ(e.unconstrained().drive.data(), free.drive.data());
  }
}

TEST(ConstrainDrive, NanTargetIsNamedBeforeAnySolve) {
  const ForwardModel model = resonant_rig(2, 2, 10);
  signal::TimeHistory target = model.apply(smooth_drive(200, 2, 204.8, 0.01, 1));
  target(12, 0) = std::numeric_limits<double>::infinity();
  try {
    constrain_drive(model, target, same_limits(2, 0.01, 1.0, 100.0));
    FAIL() << "Inf accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("Inf at sample 12"), std::string::npos) << e.what();
  }
}

TEST(ClipDrive, EveryLimitHoldsAndAFeasibleDriveIsUntouched) {
  const signal::TimeHistory wild = smooth_drive(2000, 2, 204.8, 0.2, 6);
  const std::vector<ActuatorLimits> limits = same_limits(2, 0.05, 0.3, 20.0);
  EXPECT_FALSE(within_limits(wild, limits));
  const signal::TimeHistory clipped = clip_drive(wild, limits);
  EXPECT_TRUE(within_limits(clipped, limits)) << describe(limit_use(clipped, limits));
  const signal::TimeHistory calm = smooth_drive(2000, 2, 204.8, 0.001, 6);
  ASSERT_TRUE(within_limits(calm, limits));
  EXPECT_EQ(clip_drive(calm, limits).data(), calm.data());
}
