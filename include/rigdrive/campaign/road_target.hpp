#pragma once
// A desired response that is hard for a linear method: the response of the (nonlinear) rig to
// a road-like drive — rough road with left/right correlation at long wavelengths, plus potholes
// and bumps strong enough to lift the tires off the pads. It is a response the rig can produce
// (some drive makes it), unlike an arbitrary record, so how close a strategy gets measures the
// strategy, not the target's feasibility.

#include "rigdrive/control/rig.hpp"
#include "rigdrive/signal/time_history.hpp"

#include <cstdint>

namespace rigdrive::campaign {

struct RoadSpec {
  double duration_s = 60.0;
  double sample_rate_hz = 204.8;
  double roughness_level = 0.02;  // +-3 sigma of the rough-road displacement [m]
  double f_low_hz = 0.5, f_high_hz = 30.0;
  double left_right_coherence = 0.6;  // share of the right track that follows the left one
  int bumps = 6;                  // discrete events (half-sine bumps and potholes)
  double bump_height = 0.04;      // [m]
  double bump_length_s = 0.08;
  std::uint64_t seed = 11;
};

// The road drive itself (the "true" drive, hidden from the strategies).
signal::TimeHistory road_drive(const RoadSpec& spec, Eigen::Index actuators);

// The desired response: what `rig` answers to road_drive(spec).
signal::TimeHistory road_target(control::Rig& rig, const RoadSpec& spec);

}  // namespace rigdrive::campaign
