#pragma once
// The one error of every configuration file (RIG.toml, the simulator's, campaign files,
// SCHEDULE.toml): the file cannot be read, its TOML is malformed, or a key is unknown, of the
// wrong type or out of range. what() names the file, the line where known and the full key:
// "rigdrive.toml:12: key 'playback.ramp_out_s': must be > 0".

#include <stdexcept>

namespace rigdrive::config {

class ConfigFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace rigdrive::config
