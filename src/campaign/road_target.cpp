#include "rigdrive/campaign/road_target.hpp"

#include "rigdrive/signal/excitation.hpp"

#include <cmath>
#include <numbers>
#include <random>

namespace rigdrive::campaign {

signal::TimeHistory road_drive(const RoadSpec& spec, Eigen::Index actuators) {
  signal::ExcitationSpec rough;
  rough.channels = actuators;
  rough.sample_rate_hz = spec.sample_rate_hz;
  rough.duration_s = spec.duration_s;
  rough.f_low_hz = spec.f_low_hz;
  rough.f_high_hz = spec.f_high_hz;
  rough.shape = signal::ExcitationShape::FlatVelocity;  // road profiles: displacement PSD ~ 1/n^2
  rough.corner_hz = 1.0;
  rough.start_level = rough.end_level = spec.roughness_level;
  rough.taper_s = 1.0;
  rough.seed = spec.seed;
  signal::TimeHistory road = signal::generate_excitation(rough);
  // Left and right tracks share the long wavelengths.
  const double c = spec.left_right_coherence;
  for (Eigen::Index a = 1; a < actuators; ++a) {
    road.channel(a) = c * road.channel(0) + std::sqrt(1.0 - c * c) * road.channel(a);
  }
  // Bumps and potholes, on one side or both, away from the tapered ends.
  std::mt19937_64 rng(spec.seed + 1);
  const auto width = static_cast<Eigen::Index>(spec.bump_length_s * spec.sample_rate_hz);
  const Eigen::Index margin = static_cast<Eigen::Index>(2.0 * spec.sample_rate_hz) + width;
  for (int b = 0; b < spec.bumps; ++b) {
    const Eigen::Index span = road.samples() - 2 * margin;
    if (span <= 0) break;
    const Eigen::Index at = margin + (static_cast<Eigen::Index>(rng() % static_cast<std::uint64_t>(span)));
    const double sign = (b % 2 == 0) ? 1.0 : -1.0;  // bump, pothole, bump, ...
    const auto side = static_cast<Eigen::Index>(rng() % static_cast<std::uint64_t>(actuators + 1));  // == actuators: all
    for (Eigen::Index i = 0; i < width; ++i) {
      const double shape = std::sin(std::numbers::pi * static_cast<double>(i) / static_cast<double>(width));
      for (Eigen::Index a = 0; a < actuators; ++a) {
        if (side == actuators || side == a) road(at + i, a) += sign * spec.bump_height * shape;
      }
    }
  }
  for (Eigen::Index a = 0; a < actuators; ++a) road.info(a).name = "ROAD" + std::to_string(a + 1);
  return road;
}

signal::TimeHistory road_target(control::Rig& rig, const RoadSpec& spec) {
  return rig.play(road_drive(spec, rig.drive_channels()));
}

}  // namespace rigdrive::campaign
