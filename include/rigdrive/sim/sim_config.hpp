#pragma once
// The simulated rig's configuration file (TOML; examples: config/sim-trailer.toml,
// config/sim-corners.toml): which plant, its parameters, and the nodes' protocol settings.
// Every key is optional (the defaults are plausible) but an unknown key is an error, so a typo
// cannot silently leave a default in place.

#include "rigdrive/config/config_file_error.hpp"
#include "rigdrive/sim/corners.hpp"
#include "rigdrive/sim/plant.hpp"
#include "rigdrive/sim/rig_nodes.hpp"
#include "rigdrive/sim/trailer.hpp"

#include <memory>
#include <string>

namespace rigdrive::sim {

struct SimConfig {
  std::string plant = "trailer";  // "trailer" or "corners"
  TrailerParams trailer;
  CornersParams corners;
  NodeConfig nodes;
};

// Throws config::ConfigFileError naming the file, and the line and key, of the first problem.
SimConfig load_sim_config(const std::string& path);
// The same from TOML text; `origin` names it in messages.
SimConfig parse_sim_config(const std::string& toml_text, const std::string& origin);

// The plant the configuration names ("trailer" or "corners"); `plant_override` (non-empty)
// replaces config.plant, as rigdrive-sim's --plant does.
std::unique_ptr<Plant> make_plant(const SimConfig& config, const std::string& plant_override = "");

}  // namespace rigdrive::sim
