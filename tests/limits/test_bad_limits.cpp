// Bad input to the constrained drive, per the issue: limits no drive can meet (an empty or
// inverted stroke, a velocity or acceleration limit <= 0, NaN), a model with NaN taps, and
// Ipopt stopping short. Each says what is wrong and where; where a drive was computed, the
// unconstrained one is kept in the error (the CLI writes it: test_drive_cli.cpp).

#include "limits_test_support.hpp"

#include "rigdrive/limits/constrain.hpp"

#include <gtest/gtest.h>

#include <functional>

using namespace rigdrive;
using namespace rigdrive::limits;
using namespace rigdrive::limits::testing;

namespace {

std::string invalid_message(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "(no std::invalid_argument)";
}

}  // namespace

TEST(BadLimits, LimitsNoDriveCanMeetAreInfeasibleAndNameTheActuatorAndField) {
  const ForwardModel model = resonant_rig(2, 2, 10);
  const signal::TimeHistory target = model.apply(smooth_drive(200, 2, 204.8, 0.01, 1));
  struct Case {
    const char* what;
    std::function<void(ActuatorLimits&)> spoil;
    const char* field;
  };
  const std::vector<Case> cases = {
      {"stroke 0", [](ActuatorLimits& a) { a.stroke_min_m = a.stroke_max_m = 0.0; }, "stroke_min_m"},
      {"inverted stroke", [](ActuatorLimits& a) { std::swap(a.stroke_min_m, a.stroke_max_m); }, "stroke_min_m"},
      {"NaN stroke", [](ActuatorLimits& a) { a.stroke_max_m = std::nan(""); }, "stroke_max_m"},
      {"velocity 0", [](ActuatorLimits& a) { a.max_velocity_m_s = 0.0; }, "max_velocity_m_s"},
      {"negative acceleration", [](ActuatorLimits& a) { a.max_acceleration_m_s2 = -5.0; }, "max_acceleration_m_s2"},
      {"hold outside the stroke", [](ActuatorLimits& a) { a.hold_position_m = 0.5; }, "hold position"},
  };
  for (const Case& c : cases) {
    std::vector<ActuatorLimits> limits = {actuator(0.01, 1.0, 100.0, "ACT1"), actuator(0.01, 1.0, 100.0, "ACT2")};
    c.spoil(limits[1]);
    const std::string why = invalid_message([&] { constrain_drive(model, target, limits); });
    EXPECT_NE(why.find("infeasible limits"), std::string::npos) << c.what << ": " << why;
    EXPECT_NE(why.find("'ACT2'"), std::string::npos) << c.what << ": " << why;
    EXPECT_NE(why.find(c.field), std::string::npos) << c.what << ": " << why;
  }
  // One limit per drive channel, or the count is named.
  const std::string count = invalid_message([&] { constrain_drive(model, target, {actuator(0.01, 1.0, 100.0)}); });
  EXPECT_NE(count.find("1 actuator limits given for 2 drive channels"), std::string::npos) << count;
}

TEST(BadLimits, AModelWithNaNTapsIsRefusedWhereItIsMade) {
  std::vector<Eigen::MatrixXd> taps(6, Eigen::MatrixXd::Identity(2, 2));
  taps[3](1, 0) = std::nan("");
  const std::string why = invalid_message([&] { ForwardModel(taps, 204.8); });
  EXPECT_NE(why.find("H(3)"), std::string::npos) << why;
  EXPECT_NE(why.find("not finite"), std::string::npos) << why;
}

TEST(BadLimits, IpoptStoppingShortKeepsTheUnconstrainedDriveAndSaysWhatToChange) {
  const ForwardModel model = resonant_rig(2, 2, 20);
  const signal::TimeHistory target = model.apply(smooth_drive(400, 2, 204.8, 0.03, 2));
  ConstrainOptions o;
  o.max_iterations = 1;
  o.window_s = 1.0;
  o.overlap_s = 0.4;
  const DriveSolution free = solve_drive(model, target, o.solve);
  const double peak = free.drive.data().cwiseAbs().maxCoeff();
  try {
    constrain_drive(model, target, {actuator(0.3 * peak, 1.0, 100.0, "ACT1"), actuator(0.3 * peak, 1.0, 100.0, "ACT2")}, o);
    FAIL() << "one Ipopt iteration was enough?";
  } catch (const LimitsError& e) {
    const std::string why = e.what();
    EXPECT_EQ(e.kind(), LimitsError::Kind::not_converged);
    EXPECT_NE(why.find("window of samples 0.."), std::string::npos) << why;  // where
    EXPECT_NE(why.find("Raise max_iterations"), std::string::npos) << why;   // what to change
    EXPECT_NE(why.find("unconstrained drive is kept"), std::string::npos) << why;
    // Kept whole, as solve_drive gives it: nothing lost.
    EXPECT_EQ(e.unconstrained().drive.data(), free.drive.data());
    EXPECT_EQ(e.unconstrained().drive.samples(), 400);
    EXPECT_TRUE(e.unconstrained().drive.data().allFinite());
  }
}
