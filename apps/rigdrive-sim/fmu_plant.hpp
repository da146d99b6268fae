#pragma once
// An FMU behind the simulated nodes (rigdrive-sim --fmu): the vehicle model of a co-simulation
// FMU as the sim::Plant that RigNodes samples at SYNC(t) and then steps with COMMAND(t), the
// same timing as fmu::CosimPlayer's. The FMU runs open-ended from rest (reset() starts it). Its
// actuators report their command as their position (an FMU's outputs are the responses), and
// never a stroke limit: the FMU models its own actuators, if it has any.

#include "rigdrive/fmu/cosim_player.hpp"
#include "rigdrive/sim/plant.hpp"

#include <vector>

namespace rigdrive::sim_app {

class FmuPlant final : public sim::Plant {
 public:
  FmuPlant(const std::filesystem::path& fmu_file, fmu::PlayerSetup setup);

  int actuators() const override { return static_cast<int>(player_.drive_channels()); }
  int responses() const override { return static_cast<int>(player_.response_channels()); }
  double sample_rate() const override { return player_.sample_rate(); }
  const std::vector<signal::ChannelInfo>& response_channels() const override { return player_.output_channels(); }
  const std::vector<signal::ChannelInfo>& actuator_channels() const override { return player_.input_channels(); }
  void reset() override;
  void step(std::span<const double> setpoints_m, std::span<double> positions_m, std::span<double> responses) override;
  void sample(std::span<double> positions_m, std::span<double> responses) override;
  bool at_stroke_limit(int) const override { return false; }
  long liftoff_substeps() const override { return 0; }
  std::string describe() const { return player_.describe(); }

 private:
  fmu::CosimPlayer player_;
  std::vector<double> held_;  // the command held since the last step
};

}  // namespace rigdrive::sim_app
