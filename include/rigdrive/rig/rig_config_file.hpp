#pragma once
// The rig's configuration file, RIG.toml (TOML; documented example: config/rigdrive.toml, keys in
// rigdrive.toml(5)), read into RigConfig. Every key has a default except the actuators; an unknown
// key, a wrong type or a value out of range is an error that names the file, the line and the
// key, so a typo never silently leaves a default in place.

#include "rigdrive/config/config_file_error.hpp"
#include "rigdrive/rig/rig_config.hpp"

#include <string>

namespace rigdrive::rig {

// Throws config::ConfigFileError ("FILE:LINE: key 'playback.ramp_out_s': must be > 0"), also for
// a file that cannot be read and for what validate() refuses ("FILE: rig configuration: ...").
RigConfig load_rig_config(const std::string& path);
RigConfig parse_rig_config(const std::string& toml_text, const std::string& origin);

}  // namespace rigdrive::rig
