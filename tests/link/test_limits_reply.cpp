// The `limits` reply carries every limit the drive check uses, exactly, and a name with blanks
// or commas survives it; the shipped configuration's reply fits the protocol's line.
#include "rigdrive/link/control_protocol.hpp"
#include "rigdrive/link/limits_reply.hpp"
#include "rigdrive/rig/rig_config_file.hpp"

#include <gtest/gtest.h>

#include <stdexcept>

using namespace rigdrive::link;
using namespace rigdrive::rig;

TEST(LimitsReply, CarriesTheShippedRigsLimitsExactly) {
  const RigConfig rig = load_rig_config(std::string(RIGDRIVE_SOURCE_DIR) + "/config/rigdrive.toml");
  const std::string line = limits_reply(rig);
  EXPECT_EQ(line.rfind("limits rate_hz=204.8 ", 0), 0u) << line;
  const RigConfig back = parse_limits_reply(line);
  EXPECT_EQ(back.sample_rate_hz, rig.sample_rate_hz);
  EXPECT_EQ(back.ramp_in_s, rig.ramp_in_s);
  EXPECT_EQ(back.ramp_out_s, rig.ramp_out_s);
  ASSERT_EQ(back.actuators.size(), rig.actuators.size());
  for (std::size_t i = 0; i < rig.actuators.size(); ++i) {
    const ActuatorConfig &a = rig.actuators[i], &b = back.actuators[i];
    EXPECT_EQ(b.name, a.name);
    EXPECT_EQ(b.node, a.node);
    EXPECT_EQ(b.stroke_min_m, a.stroke_min_m);
    EXPECT_EQ(b.stroke_max_m, a.stroke_max_m);
    EXPECT_EQ(b.max_velocity_m_s, a.max_velocity_m_s);
    EXPECT_EQ(b.max_acceleration_m_s2, a.max_acceleration_m_s2);
    EXPECT_EQ(b.hold_position_m, a.hold_position_m);
  }
}

TEST(LimitsReply, OddNamesAndThirtyTwoActuatorsFitOneLine) {
  RigConfig rig;
  rig.sample_rate_hz = 409.6;
  for (int i = 0; i < 32; ++i) {
    ActuatorConfig a;
    a.name = "LEFT FRONT,Z=" + std::to_string(i) + "%";
    a.node = static_cast<std::uint8_t>(i + 1);
    a.stroke_min_m = -0.123456789012345;
    a.stroke_max_m = 0.0987654321098765;
    a.max_velocity_m_s = 1.234567890123;
    a.max_acceleration_m_s2 = 123.456789012345;
    a.hold_position_m = -0.00123456789;
    rig.actuators.push_back(a);
  }
  const std::string line = limits_reply(rig);
  EXPECT_LT(line.size() + 1, max_line_bytes);
  const RigConfig back = parse_limits_reply(line);
  ASSERT_EQ(back.actuators.size(), 32u);
  EXPECT_EQ(back.actuators[31].name, "LEFT FRONT,Z=31%");
  EXPECT_EQ(back.actuators[31].stroke_min_m, -0.123456789012345);
  EXPECT_EQ(back.actuators[31].hold_position_m, -0.00123456789);
  EXPECT_THROW(parse_limits_reply("status state=idle"), std::runtime_error);
  EXPECT_THROW(parse_limits_reply("limits rate_hz=204.8 actuator=A,1,x,0.1,1,1,0"), std::runtime_error);
}
