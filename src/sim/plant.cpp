#include "rigdrive/sim/plant.hpp"
#include "rigdrive/signal/sample_rate.hpp"

#include <cmath>
#include <stdexcept>

namespace rigdrive::sim {

signal::TimeHistory simulate(Plant& plant, const signal::TimeHistory& drive) {
  if (drive.channels() != plant.actuators()) {
    throw std::invalid_argument("simulate: the drive has " + std::to_string(drive.channels()) +
                                " channels, the plant " + std::to_string(plant.actuators()) +
                                " actuators");
  }
  if (!signal::same_rate(drive, plant.sample_rate())) {
    throw std::invalid_argument("simulate: the drive runs at " +
                                signal::describe_rates(drive, plant.sample_rate(), "the plant's rate"));
  }
  plant.reset();
  signal::TimeHistory response(plant.response_channels(), plant.sample_rate(), drive.samples());
  std::vector<double> setpoints(plant.actuators()), positions(plant.actuators()), values(plant.responses());
  for (Eigen::Index t = 0; t < drive.samples(); ++t) {
    for (int a = 0; a < plant.actuators(); ++a) setpoints[a] = drive(t, a);
    plant.step(setpoints, positions, values);
    for (int j = 0; j < plant.responses(); ++j) response(t, j) = values[j];
  }
  return response;
}

}  // namespace rigdrive::sim
