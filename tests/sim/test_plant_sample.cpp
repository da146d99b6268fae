// Plant::sample reads what step() reports first and changes nothing: an FMU of the plant
// (tests/fmu) reads its outputs with it between communication steps.
#include "rigdrive/sim/corners.hpp"
#include "rigdrive/sim/trailer.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace {

void check_sample(rigdrive::sim::Plant& plant) {
  const auto n = static_cast<std::size_t>(plant.actuators()), m = static_cast<std::size_t>(plant.responses());
  std::vector<double> set(n), pos(n), resp(m), pos2(n), resp2(m), pos3(n), resp3(m);
  plant.reset();
  for (int t = 0; t < 300; ++t) {
    for (std::size_t a = 0; a < n; ++a) set[a] = 0.02 * std::sin(0.05 * t + static_cast<double>(a));
    plant.sample(pos, resp);
    plant.sample(pos2, resp2);  // twice: nothing advanced in between
    plant.step(set, pos3, resp3);
    ASSERT_EQ(pos, pos2);
    ASSERT_EQ(resp, resp2);
    ASSERT_EQ(pos, pos3) << "tick " << t;
    ASSERT_EQ(resp, resp3) << "tick " << t;
  }
  EXPECT_GT(std::abs(resp[0]), 1e-3);  // the plant did move
}

}  // namespace

TEST(PlantSample, TrailerReportsWhatStepReportsFirstWithoutAdvancing) {
  rigdrive::sim::TrailerAxle plant{rigdrive::sim::TrailerParams{}};
  check_sample(plant);
}

TEST(PlantSample, CornersReportsWhatStepReportsFirstWithoutAdvancing) {
  rigdrive::sim::CornersVehicle plant{rigdrive::sim::CornersParams{}};
  check_sample(plant);
}
