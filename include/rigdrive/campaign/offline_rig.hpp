#pragma once
// A rig in the computer: the plant models of rigdrive-sim run in-process, no CAN, as fast as the
// CPU allows. Each play starts the plant from rest, as a rig starts each run from the hold
// position, so a drive always gives the same response.

#include "rigdrive/control/rig.hpp"
#include "rigdrive/sim/plant.hpp"

#include <memory>

namespace rigdrive::campaign {

class OfflineRig final : public control::Rig {
 public:
  explicit OfflineRig(std::unique_ptr<sim::Plant> plant);
  signal::TimeHistory play(const signal::TimeHistory& drive) override;
  Eigen::Index drive_channels() const override { return plant_->actuators(); }
  Eigen::Index response_channels() const override { return plant_->responses(); }
  double sample_rate() const override { return plant_->sample_rate(); }
  std::string describe() const override;
  sim::Plant& plant() { return *plant_; }
  int plays() const { return plays_; }
  long liftoff_substeps_last_play() const { return liftoff_last_; }

 private:
  std::unique_ptr<sim::Plant> plant_;
  int plays_ = 0;
  long liftoff_last_ = 0;
};

}  // namespace rigdrive::campaign
