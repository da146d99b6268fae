#pragma once
// The trailer rig the tests describe in code: actuators LEFT_Z and RIGHT_Z on nodes 1 and 2 (as
// config/rigdrive.toml has them), the spindle accelerations SPINDLE_L_AZ and SPINDLE_R_AZ on
// channels 1 and 2 (as the simulated trailer axle, sim/trailer.cpp, names them). One description,
// so the daemon's, the schedule's and the drive check's tests speak of the same rig; a test whose
// numbers are worked out from the limits states the limits it uses.

#include "rigdrive/rig/rig_config.hpp"

#include <cstdint>

namespace rigdrive::test {

struct TrailerLimits {
  double sample_rate_hz = 204.8;
  double ramp_s = 0.25;  // ramp in and ramp out
  double stroke_m = 0.08;  // each actuator from -stroke_m to +stroke_m
  double max_velocity_m_s = 1.0;
  double max_acceleration_m_s2 = 100.0;
};

inline rig::RigConfig trailer_rig(const TrailerLimits& limits, rig::Pacing pacing = rig::Pacing::lockstep) {
  rig::RigConfig rig;
  rig.sample_rate_hz = limits.sample_rate_hz;
  rig.pacing = pacing;
  rig.ramp_in_s = limits.ramp_s;
  rig.ramp_out_s = limits.ramp_s;
  for (int i = 0; i < 2; ++i) {
    rig::ActuatorConfig a;
    a.name = i == 0 ? "LEFT_Z" : "RIGHT_Z";
    a.node = static_cast<std::uint8_t>(i + 1);
    a.stroke_min_m = -limits.stroke_m;
    a.stroke_max_m = limits.stroke_m;
    a.max_velocity_m_s = limits.max_velocity_m_s;
    a.max_acceleration_m_s2 = limits.max_acceleration_m_s2;
    rig.actuators.push_back(a);
  }
  rig.responses.push_back({"SPINDLE_L_AZ", "m/s^2", 1});
  rig.responses.push_back({"SPINDLE_R_AZ", "m/s^2", 2});
  rig::validate(rig);
  return rig;
}

inline rig::RigConfig trailer_rig(rig::Pacing pacing = rig::Pacing::lockstep) { return trailer_rig(TrailerLimits{}, pacing); }

}  // namespace rigdrive::test
