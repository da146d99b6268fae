#include "rigdrive/sim/trailer.hpp"

#include "drive_helpers.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace rigdrive;
using namespace rigdrive::sim;

namespace {

constexpr double rate = 204.8;

TrailerParams linear_params() {
  TrailerParams p;
  p.linear = true;
  return p;
}

double max_abs(const Eigen::MatrixXd& m) { return m.cwiseAbs().maxCoeff(); }

}  // namespace

TEST(Trailer, AtRestWithZeroDriveStaysExactlyAtRest) {
  TrailerAxle plant{TrailerParams{}};
  signal::TimeHistory zero(signal::numbered_channels(2, "m"), rate, 512);
  const signal::TimeHistory y = simulate(plant, zero);
  EXPECT_EQ(max_abs(y.data()), 0.0);
  EXPECT_EQ(y.info(0).name, "SPINDLE_L_AZ");
  EXPECT_EQ(y.info(1).unit, "m/s^2");
}

TEST(Trailer, LinearSwitchGivesSuperposition) {
  TrailerAxle plant{linear_params()};
  const auto u1 = test::noise_drive(2, rate, 2048, 0.01, 15, 1);
  const auto u2 = test::noise_drive(2, rate, 2048, 0.01, 15, 2);
  signal::TimeHistory u12 = u1;
  u12.data() += u2.data();
  const Eigen::MatrixXd y1 = simulate(plant, u1).data();
  const Eigen::MatrixXd y2 = simulate(plant, u2).data();
  const Eigen::MatrixXd y12 = simulate(plant, u12).data();
  ASSERT_GT(max_abs(y12), 1.0);  // m/s^2: the test drives something
  EXPECT_LT(max_abs(y12 - y1 - y2), 1e-10 * max_abs(y12));
  signal::TimeHistory u3 = u1;
  u3.data() *= -3.0;
  EXPECT_LT(max_abs(simulate(plant, u3).data() + 3.0 * y1), 1e-10 * max_abs(y1) * 3);
}

TEST(Trailer, NonlinearViolatesSuperpositionAtLargeAmplitude) {
  TrailerAxle plant{TrailerParams{}};
  const auto u1 = test::noise_drive(2, rate, 2048, 0.0125, 20, 1);
  const auto u2 = test::noise_drive(2, rate, 2048, 0.0125, 20, 2);
  signal::TimeHistory u12 = u1;
  u12.data() += u2.data();
  const Eigen::MatrixXd y1 = simulate(plant, u1).data();
  const Eigen::MatrixXd y2 = simulate(plant, u2).data();
  const Eigen::MatrixXd y12 = simulate(plant, u12).data();
  const double violation = (y12 - y1 - y2).norm() / y12.norm();
  EXPECT_GT(violation, 0.05) << "relative superposition error " << violation;
}

TEST(Trailer, TireLiftsOffAtLargeAmplitudeOnly) {
  TrailerAxle plant{TrailerParams{}};
  simulate(plant, test::noise_drive(2, rate, 2048, 0.001, 20, 3));
  EXPECT_EQ(plant.liftoff_substeps(), 0);
  simulate(plant, test::noise_drive(2, rate, 2048, 0.025, 25, 3));
  EXPECT_GT(plant.liftoff_substeps(), 0);
  // The linear model never lifts off, whatever the amplitude.
  TrailerAxle lin{linear_params()};
  simulate(lin, test::noise_drive(2, rate, 2048, 0.025, 25, 3));
  EXPECT_EQ(lin.liftoff_substeps(), 0);
  EXPECT_NEAR(plant.static_tire_deflection(), 0.5 * 720 * 9.81 / 200e3, 1e-12);
}

TEST(Trailer, ServoVelocityIsSaturated) {
  TrailerAxle plant{TrailerParams{}};
  signal::TimeHistory step(signal::numbered_channels(2, "m"), rate, 200);
  step.data().bottomRows(150).setConstant(0.08);  // an 80 mm step
  std::vector<double> sp(2), pos(2), y(2), prev(2, 0.0);
  double fastest = 0;
  for (Eigen::Index t = 0; t < step.samples(); ++t) {
    sp = {step(t, 0), step(t, 1)};
    plant.step(sp, pos, y);
    fastest = std::max(fastest, std::abs(pos[0] - prev[0]) * rate);
    prev = pos;
  }
  EXPECT_LE(fastest, 1.0 + 1e-9);  // max_velocity
  EXPECT_GT(fastest, 0.9);         // and it does saturate
  EXPECT_NEAR(pos[0], 0.08, 1e-4);  // and settles on the setpoint
}

TEST(Trailer, AxleCouplesLeftAndRightInRoll) {
  TrailerAxle plant{linear_params()};
  auto left_only = test::noise_drive(2, rate, 1024, 0.005, 15, 4);
  left_only.channel(1).setZero();
  const Eigen::MatrixXd y = simulate(plant, left_only).data();
  EXPECT_GT(y.col(1).cwiseAbs().maxCoeff(), 0.1 * y.col(0).cwiseAbs().maxCoeff());
}

TEST(Trailer, EnergyDecaysAfterTheDriveStops) {
  for (const bool linear : {true, false}) {
    TrailerParams p;
    p.linear = linear;
    TrailerAxle plant{p};
    auto u = test::noise_drive(2, rate, 2048, 0.01, 15, 5);
    std::vector<double> sp(2), pos(2), y(2);
    double peak = 0;
    for (Eigen::Index t = 0; t < u.samples(); ++t) {
      sp = {u(t, 0), u(t, 1)};
      plant.step(sp, pos, y);
      peak = std::max(peak, plant.energy());
    }
    sp = {0.0, 0.0};
    double previous = plant.energy();
    int increases = 0;
    for (int t = 0; t < 5 * 205; ++t) {
      plant.step(sp, pos, y);
      const double e = plant.energy();
      ASSERT_TRUE(std::isfinite(e));
      if (t > 100 && e > previous * (1 + 1e-9)) ++increases;  // the servo has settled by then
      previous = e;
    }
    EXPECT_GT(peak, 1.0) << "J";
    EXPECT_LT(plant.energy(), 1e-6 * peak) << (linear ? "linear" : "nonlinear");
    EXPECT_EQ(increases, 0) << (linear ? "linear" : "nonlinear");
  }
}

TEST(Trailer, IsDeterministic) {
  TrailerAxle a{TrailerParams{}}, b{TrailerParams{}};
  const auto u = test::noise_drive(2, rate, 1024, 0.02, 25, 6);
  const Eigen::MatrixXd ya = simulate(a, u).data();
  const Eigen::MatrixXd yb = simulate(b, u).data();
  EXPECT_EQ((ya - yb).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(a.liftoff_substeps(), b.liftoff_substeps());
  // simulate() resets, so a second run on the same object repeats the first.
  EXPECT_EQ((simulate(a, u).data() - ya).cwiseAbs().maxCoeff(), 0.0);
}

TEST(Trailer, BadParametersAreNamed) {
  TrailerParams p;
  p.axle_mass = -1;
  try {
    TrailerAxle plant{p};
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("axle.mass"), std::string::npos) << e.what();
  }
  p = TrailerParams{};
  p.substeps = 1;
  p.servo.bandwidth_hz = 200;
  EXPECT_THROW(TrailerAxle{p}, std::invalid_argument);
}

TEST(Trailer, SimulateChecksTheDriveShape) {
  TrailerAxle plant{TrailerParams{}};
  EXPECT_THROW(simulate(plant, signal::TimeHistory(signal::numbered_channels(3), rate, 10)), std::invalid_argument);
  EXPECT_THROW(simulate(plant, signal::TimeHistory(signal::numbered_channels(2), 100.0, 10)), std::invalid_argument);
}

TEST(Trailer, CountsEachTiresLiftoffOnItsOwn) {
  TrailerAxle plant{TrailerParams{}};
  signal::TimeHistory left_only = test::noise_drive(2, rate, 2048, 0.025, 25, 3);
  left_only.data().col(1).setZero();
  simulate(plant, left_only);
  const long left = plant.tire_liftoff_substeps(0), right = plant.tire_liftoff_substeps(1);
  EXPECT_GT(left, 0);
  EXPECT_GT(left, right);  // the tire under the moving pad flies more
  EXPECT_LE(std::max(left, right), plant.liftoff_substeps());  // any tire off
  EXPECT_LE(plant.liftoff_substeps(), left + right);
  EXPECT_EQ(plant.tire_liftoff_substeps(2), 0);  // no such tire
  plant.reset();
  EXPECT_EQ(plant.tire_liftoff_substeps(0), 0);
}
