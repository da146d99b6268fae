#include "rigdrive/campaign/offline_rig.hpp"
#include "rigdrive/signal/sample_rate.hpp"

#include <stdexcept>

namespace rigdrive::campaign {

OfflineRig::OfflineRig(std::unique_ptr<sim::Plant> plant) : plant_(std::move(plant)) {
  if (!plant_) throw std::invalid_argument("offline rig: no plant");
}

signal::TimeHistory OfflineRig::play(const signal::TimeHistory& drive) {
  if (drive.channels() != plant_->actuators()) {
    throw std::invalid_argument("offline rig: the drive has " + std::to_string(drive.channels()) +
                                " channels, the rig has " + std::to_string(plant_->actuators()) + " actuators");
  }
  if (!signal::same_rate(drive, plant_->sample_rate())) {
    throw std::invalid_argument("offline rig: the drive runs at " +
                                signal::describe_rates(drive, plant_->sample_rate(), "the rig's rate"));
  }
  signal::TimeHistory response = sim::simulate(*plant_, drive);  // resets the plant to rest first
  liftoff_last_ = plant_->liftoff_substeps();
  ++plays_;
  return response;
}

std::string OfflineRig::describe() const {
  return "in-process simulated rig: " + std::to_string(plant_->actuators()) + " actuators, " +
         std::to_string(plant_->responses()) + " responses at " + std::to_string(plant_->sample_rate()) + " Hz";
}

}  // namespace rigdrive::campaign
