#include "fmu_plant.hpp"

#include <algorithm>

namespace rigdrive::sim_app {

FmuPlant::FmuPlant(const std::filesystem::path& fmu_file, fmu::PlayerSetup setup)
    : player_(fmu_file, std::move(setup)), held_(static_cast<std::size_t>(player_.drive_channels()), 0.0) {}

void FmuPlant::reset() {
  player_.start(0);
  std::fill(held_.begin(), held_.end(), 0.0);
}

void FmuPlant::sample(std::span<double> positions_m, std::span<double> responses) {
  player_.sample(responses);
  std::copy(held_.begin(), held_.end(), positions_m.begin());
}

void FmuPlant::step(std::span<const double> setpoints_m, std::span<double> positions_m, std::span<double> responses) {
  sample(positions_m, responses);
  player_.advance(setpoints_m);
  std::copy(setpoints_m.begin(), setpoints_m.end(), held_.begin());
}

}  // namespace rigdrive::sim_app
