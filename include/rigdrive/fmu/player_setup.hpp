#pragma once
// How an FMU is played as a rig (cosim_player.hpp says what each field does): kept apart from
// the importer so that a campaign file can carry it without loading anything.

#include <string>
#include <utility>
#include <vector>

namespace rigdrive::fmu {

struct PlayerSetup {
  std::vector<std::string> inputs;   // FMU Real inputs of the drive channels; empty: all, in order
  std::vector<std::string> outputs;  // FMU Real outputs of the response channels; empty: all
  double sample_rate_hz = 0;         // the rig's; 0: 1 / the FMU's DefaultExperiment stepSize
  int steps_per_tick = 1;            // communication steps per rig period, the command held
  std::vector<std::pair<std::string, double>> parameters;  // start values of Real parameters
};

}  // namespace rigdrive::fmu
