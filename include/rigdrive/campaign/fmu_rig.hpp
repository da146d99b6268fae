#pragma once
// A vehicle model as the rig: an FMI 2.0 co-simulation FMU played tick by tick with the
// protocol's timing (fmu/cosim_player.hpp). Each play starts the FMU from rest, as a rig starts
// each run from the hold position, and the campaign journals its plays like any rig's, so a
// campaign against an FMU resumes like one against the rig.

#include "rigdrive/control/rig.hpp"
#include "rigdrive/fmu/cosim_player.hpp"

#include <filesystem>

namespace rigdrive::campaign {

// Empty setup.inputs (outputs) default to the channel names of `names_drive` (`names_target`),
// RPC III files, when every one of them is a Real input (output) of the FMU; otherwise to all
// of them (fmu/cosim_player.hpp). So a target recorded on the vehicle picks its channels by name.
class FmuRig final : public control::Rig {
 public:
  FmuRig(const std::filesystem::path& fmu_file, fmu::PlayerSetup setup, const std::filesystem::path& names_drive = {},
         const std::filesystem::path& names_target = {});
  signal::TimeHistory play(const signal::TimeHistory& drive) override;
  Eigen::Index drive_channels() const override { return player_.drive_channels(); }
  Eigen::Index response_channels() const override { return player_.response_channels(); }
  double sample_rate() const override { return player_.sample_rate(); }
  std::string describe() const override { return player_.describe(); }
  const fmu::CosimPlayer& player() const { return player_; }
  int plays() const { return plays_; }

 private:
  fmu::CosimPlayer player_;
  int plays_ = 0;
};

}  // namespace rigdrive::campaign
