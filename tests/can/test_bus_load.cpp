// Bus load against PROTOCOL.md's figures, with the arithmetic written out here independently.

#include "rigdrive/can/bus_load.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

using namespace rigdrive::can;

TEST(BusLoad, FrameBits) {
  EXPECT_EQ(frame_bits_nominal(8), 111);
  EXPECT_EQ(frame_bits_worst(8), 135);
  EXPECT_EQ(frame_bits_nominal(4), 79);
  EXPECT_EQ(frame_bits_worst(1), 65);
}

TEST(BusLoad, TwoActuatorsTwoResponsesAt204_8Hz) {
  const BusLoadConfig config{2, 2, 204.8, 1e6, true};
  const BusLoad load = compute_bus_load(config);
  // Per tick: 6 eight-byte frames and SYNC (4 bytes).
  EXPECT_DOUBLE_EQ(load.nominal_bits_per_tick, 6 * 111 + 79);
  EXPECT_DOUBLE_EQ(load.worst_bits_per_tick, 6 * 135 + 95);
  // Heartbeats: 4 nodes x 10 per second.
  EXPECT_NEAR(load.nominal_fraction, (745 * 204.8 + 4 * 10 * 55) / 1e6, 1e-12);
  EXPECT_NEAR(load.worst_fraction, (905 * 204.8 + 4 * 10 * 65) / 1e6, 1e-12);
  // PROTOCOL.md: "16 % nominal, 19 % worst case". Its round figures count SYNC as 8 bytes
  // (7 x 111 x 204.8 = 15.9 %); the exact load is within a percentage point of both.
  EXPECT_NEAR(100 * load.nominal_fraction, 16.0, 1.0);
  EXPECT_NEAR(100 * load.worst_fraction, 19.0, 0.5);
  EXPECT_TRUE(load.fits());
  EXPECT_NO_THROW(require_bus_load_fits(config));
  EXPECT_EQ(describe(config, load),
            "2 actuators + 2 responses at 204.8 Hz, 1000 kbit/s: 15.5 % nominal, 18.8 % worst case");
}

TEST(BusLoad, ProtocolExampleCountingSyncAsEightBytes) {
  // The reading behind PROTOCOL.md's rounded figures, reproduced for the record.
  EXPECT_EQ(std::lround(100 * 7 * 111 * 204.8 / 1e6), 16);
  EXPECT_EQ(std::lround(100 * 7 * 135 * 204.8 / 1e6), 19);
}

TEST(BusLoad, FourActuatorsTwelveResponsesAt409_6HzDoesNotFit) {
  const BusLoadConfig config{4, 12, 409.6, 1e6, true};
  const BusLoad load = compute_bus_load(config);
  EXPECT_NEAR(load.worst_fraction, ((20 * 135 + 95) * 409.6 + 6 * 10 * 65) / 1e6, 1e-12);
  EXPECT_GT(load.worst_fraction, 1.0);  // more than the bus can carry at all
  EXPECT_FALSE(load.fits());
  try {
    require_bus_load_fits(config);
    FAIL() << "a configuration above 70 % worst case was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("4 actuators + 12 responses at 409.6 Hz"), std::string::npos)
        << e.what();
  }
}

TEST(BusLoad, LimitIsSeventyPercentWorstCase) {
  // Largest response count that fits with 4 actuators at 204.8 Hz: worst bits/s <= 700000.
  int largest = -1;
  for (int m = 0; m <= 64; ++m) {
    const double worst = ((8 + m) * 135 + 95) * 204.8 + 6 * 10 * 65;
    if (worst <= 0.7e6) largest = m;
  }
  ASSERT_GT(largest, 0);
  EXPECT_TRUE(compute_bus_load({4, largest, 204.8, 1e6, true}).fits());
  EXPECT_FALSE(compute_bus_load({4, largest + 1, 204.8, 1e6, true}).fits());
}

TEST(BusLoad, BadConfigurationsAreRefused) {
  EXPECT_THROW(compute_bus_load({0, 2, 204.8, 1e6, true}), std::invalid_argument);
  EXPECT_THROW(compute_bus_load({33, 2, 204.8, 1e6, true}), std::invalid_argument);
  EXPECT_THROW(compute_bus_load({2, 65, 204.8, 1e6, true}), std::invalid_argument);
  EXPECT_THROW(compute_bus_load({2, 2, 0.0, 1e6, true}), std::invalid_argument);
}
