#pragma once
// The daemon's configuration file (TOML; documented example: config/rigdrive.toml). Every key has
// a default except the actuators; an unknown key, a wrong type or a value out of range is an error
// that names the file, the line and the key, so a typo never silently leaves a default in place.

#include "rigdrive/rig/rig_config.hpp"

#include <stdexcept>
#include <string>

namespace rigdrive::daemon {

class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Throws ConfigError ("FILE:LINE: key 'playback.ramp_out_s': must be > 0").
rig::RigConfig load_rig_config(const std::string& path);
rig::RigConfig parse_rig_config(const std::string& toml_text, const std::string& origin);

}  // namespace rigdrive::daemon
