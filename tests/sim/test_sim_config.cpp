#include "rigdrive/sim/sim_config.hpp"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

using namespace rigdrive::sim;

namespace {

std::string config_dir() { return std::string(RIGDRIVE_TEST_SCRIPTS_DIR) + "/../../config/"; }

std::string error_of(const std::string& text) {
  try {
    parse_sim_config(text, "test.toml");
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(SimConfig, ShippedTrailerFileHoldsTheDefaults) {
  const SimConfig c = load_sim_config(config_dir() + "sim-trailer.toml");
  EXPECT_EQ(c.plant, "trailer");
  const TrailerParams d;
  EXPECT_DOUBLE_EQ(c.trailer.body_mass, d.body_mass);
  EXPECT_DOUBLE_EQ(c.trailer.tire.stiffness, d.tire.stiffness);
  EXPECT_DOUBLE_EQ(c.trailer.suspension.damping_rebound, d.suspension.damping_rebound);
  EXPECT_DOUBLE_EQ(c.trailer.servo.max_velocity, d.servo.max_velocity);
  EXPECT_EQ(c.trailer.substeps, d.substeps);
  EXPECT_FALSE(c.trailer.linear);
  EXPECT_EQ(c.nodes.host_heartbeat_timeout, std::chrono::milliseconds(300));
  EXPECT_DOUBLE_EQ(c.nodes.scale_m, 1e-6);
  EXPECT_EQ(make_plant(c)->actuators(), 2);
}

TEST(SimConfig, ShippedCornersFileIsAFourPoster) {
  const SimConfig c = load_sim_config(config_dir() + "sim-corners.toml");
  EXPECT_EQ(c.plant, "corners");
  ASSERT_EQ(c.corners.corners.size(), 4U);
  EXPECT_EQ(c.corners.corners[3].name, "RR");
  EXPECT_DOUBLE_EQ(c.corners.corners[2].x, -1.4);
  const auto plant = make_plant(c);
  EXPECT_EQ(plant->actuators(), 4);
  EXPECT_EQ(plant->responses(), 8);
}

TEST(SimConfig, LinearSwitchAndOverrides) {
  const SimConfig c = parse_sim_config("linear = true\nsubsteps = 20\n[tire]\nstiffness = 1.5e5\n", "t");
  EXPECT_TRUE(c.trailer.linear);
  EXPECT_EQ(c.trailer.substeps, 20);
  EXPECT_DOUBLE_EQ(c.trailer.tire.stiffness, 1.5e5);
  EXPECT_EQ(make_plant(c, "corners")->actuators(), 4);  // --plant corners with default corners
  EXPECT_THROW(make_plant(c, "boat"), std::invalid_argument);
}

TEST(SimConfig, ErrorsNameTheFileTheLineAndTheKey) {
  EXPECT_NE(error_of("[body]\nmas = 600\n").find("test.toml:2: key 'body.mas': unknown key"), std::string::npos);
  EXPECT_NE(error_of("[bdy]\nmass = 600\n").find("test.toml:1: key 'bdy': unknown key"), std::string::npos);
  EXPECT_NE(error_of("[body]\nmass = \"heavy\"\n").find("test.toml:2: key 'body.mass': must be a number"),
            std::string::npos);
  EXPECT_NE(error_of("[body]\nmass = nan\n").find("key 'body.mass': must be finite"), std::string::npos);
  EXPECT_NE(error_of("plant = \"boat\"\n").find("test.toml:1: key 'plant': must be one of"), std::string::npos);
  EXPECT_NE(error_of("substeps = 2.5\n").find("key 'substeps': must be an integer"), std::string::npos);
  EXPECT_NE(error_of("[axle]\nmass = -3\n").find("axle.mass must be positive"), std::string::npos);
  EXPECT_NE(error_of("[[corner]]\nname = \"A\"\n").find("key 'corner': belongs to plant = \"corners\""),
            std::string::npos);
  EXPECT_NE(error_of("[body\nmass = 1\n").find("test.toml:1:"), std::string::npos);
  EXPECT_NE(error_of("plant = \"corners\"\n[[corner]]\nname = \"A\"\nz = 1\n").find("test.toml:4: key 'corner[0].z'"),
            std::string::npos);
  EXPECT_NE(error_of("plant = \"corners\"\n[axle]\nmass = 1\n").find("key 'axle': belongs to plant = \"trailer\""),
            std::string::npos);
  EXPECT_NE(error_of("[nodes]\nheartbeat_period_ms = -1\n").find("test.toml:2: key 'nodes.heartbeat_period_ms'"),
            std::string::npos);
  EXPECT_THROW(load_sim_config("/nonexistent/sim.toml"), std::runtime_error);
}
