#include "rigdrive/sim/corners.hpp"

#include "drive_helpers.hpp"

#include <gtest/gtest.h>

using namespace rigdrive;
using namespace rigdrive::sim;

namespace {
constexpr double rate = 204.8;
double max_abs(const Eigen::MatrixXd& m) { return m.cwiseAbs().maxCoeff(); }
}  // namespace

TEST(Corners, FourPosterShapeAndStaticLoads) {
  CornersVehicle car{CornersParams{}};
  EXPECT_EQ(car.actuators(), 4);
  EXPECT_EQ(car.responses(), 8);
  EXPECT_EQ(car.response_channels()[0].name, "LF_SPINDLE_AZ");
  EXPECT_EQ(car.response_channels()[7].name, "RR_BODY_AZ");
  // Loads carry the whole weight, and the moments about the centre of gravity balance.
  const auto& p = car.params();
  double total = 0, roll = 0, pitch = 0;
  for (int i = 0; i < 4; ++i) {
    const double body_share = car.static_tire_loads()[i] - p.corners[i].unsprung_mass * p.gravity;
    total += car.static_tire_loads()[i];
    roll += p.corners[i].y * body_share;
    pitch += p.corners[i].x * body_share;
  }
  EXPECT_NEAR(total, (1400 + 2 * 45 + 2 * 40) * 9.81, 1e-6);
  EXPECT_NEAR(roll, 0, 1e-6);
  EXPECT_NEAR(pitch, 0, 1e-6);
  // The CG is nearer the front axle (1.3 m vs 1.4 m), so the fronts carry more body weight.
  EXPECT_GT(car.static_tire_loads()[0] - 45 * 9.81, car.static_tire_loads()[2] - 40 * 9.81);
}

TEST(Corners, LinearSwitchGivesSuperposition) {
  CornersParams p;
  p.linear = true;
  CornersVehicle car{p};
  const auto u1 = test::noise_drive(4, rate, 1024, 0.01, 15, 1);
  const auto u2 = test::noise_drive(4, rate, 1024, 0.01, 15, 2);
  signal::TimeHistory u12 = u1;
  u12.data() += u2.data();
  const Eigen::MatrixXd y1 = simulate(car, u1).data(), y2 = simulate(car, u2).data();
  const Eigen::MatrixXd y12 = simulate(car, u12).data();
  ASSERT_GT(max_abs(y12), 1.0);
  EXPECT_LT(max_abs(y12 - y1 - y2), 1e-10 * max_abs(y12));
}

TEST(Corners, NonlinearAtLargeAmplitudeWithLiftoff) {
  CornersVehicle car{CornersParams{}};
  const auto u1 = test::noise_drive(4, rate, 1024, 0.0125, 25, 1);
  const auto u2 = test::noise_drive(4, rate, 1024, 0.0125, 25, 2);
  signal::TimeHistory u12 = u1;
  u12.data() += u2.data();
  const Eigen::MatrixXd y1 = simulate(car, u1).data(), y2 = simulate(car, u2).data();
  const Eigen::MatrixXd y12 = simulate(car, u12).data();
  EXPECT_GT(car.liftoff_substeps(), 0);
  EXPECT_GT((y12 - y1 - y2).norm() / y12.norm(), 0.05);
}

TEST(Corners, SymmetricHeaveGivesSymmetricResponse) {
  CornersVehicle car{CornersParams{}};
  auto heave = test::noise_drive(1, rate, 1024, 0.005, 15, 3);
  signal::TimeHistory u(signal::numbered_channels(4, "m"), rate, 1024);
  for (int c = 0; c < 4; ++c) u.channel(c) = heave.channel(0);
  const Eigen::MatrixXd y = simulate(car, u).data();
  EXPECT_LT(max_abs(y.col(0) - y.col(1)), 1e-9 * max_abs(y.col(0)));  // LF = RF
  EXPECT_LT(max_abs(y.col(2) - y.col(3)), 1e-9 * max_abs(y.col(2)));  // LR = RR
  EXPECT_GT(max_abs(y.col(0) - y.col(2)), 1e-3 * max_abs(y.col(0)));  // front differs from rear
}

TEST(Corners, RefusesCornersOnOneLineAndACentreOfGravityOutside) {
  CornersParams line;
  line.corners = {{"A", 1, 0, 40}, {"B", 0, 0, 40}, {"C", -1, 0, 40}};
  EXPECT_THROW(CornersVehicle{line}, std::invalid_argument);
  CornersParams outside;
  outside.corners = {{"A", 2.0, 0.5, 40}, {"B", 2.0, -0.5, 40}, {"C", 1.0, 0, 40}};
  try {
    CornersVehicle car{outside};
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("centre of gravity"), std::string::npos) << e.what();
  }
  CornersParams two;
  two.corners.resize(2);
  EXPECT_THROW(CornersVehicle{two}, std::invalid_argument);
}

TEST(Corners, SixCornersWork) {
  CornersParams p;
  p.corners = {{"LF", 1.5, 0.8, 45}, {"RF", 1.5, -0.8, 45}, {"LM", 0, 0.8, 45},
               {"RM", 0, -0.8, 45}, {"LR", -1.5, 0.8, 45}, {"RR", -1.5, -0.8, 45}};
  CornersVehicle truck{p};
  const auto y = simulate(truck, test::noise_drive(6, rate, 512, 0.005, 15, 4));
  EXPECT_EQ(y.channels(), 12);
  EXPECT_TRUE(y.data().allFinite());
}

TEST(Corners, CountsEachTiresLiftoffOnItsOwn) {
  CornersVehicle car{CornersParams{}};
  signal::TimeHistory front_left = test::noise_drive(4, rate, 1024, 0.025, 25, 1);
  front_left.data().rightCols(3).setZero();
  simulate(car, front_left);
  long most = 0, sum = 0;
  for (int a = 1; a < 4; ++a) {
    EXPECT_LT(car.tire_liftoff_substeps(a), car.tire_liftoff_substeps(0)) << "tire " << a;
    most = std::max(most, car.tire_liftoff_substeps(a));
    sum += car.tire_liftoff_substeps(a);
  }
  EXPECT_GT(car.tire_liftoff_substeps(0), 0);
  EXPECT_LE(std::max(most, car.tire_liftoff_substeps(0)), car.liftoff_substeps());
  EXPECT_LE(car.liftoff_substeps(), sum + car.tire_liftoff_substeps(0));
  car.reset();
  EXPECT_EQ(car.tire_liftoff_substeps(0), 0);
}
