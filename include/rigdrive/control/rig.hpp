#pragma once
// What drive iteration needs of a rig: play a drive, give back the response it produced.
// Implemented by the offline in-process simulated rig (sim/), and by the daemon on a real rig.

#include "rigdrive/signal/time_history.hpp"

#include <string>

namespace rigdrive::control {

class Rig {
 public:
  virtual ~Rig() = default;
  // Plays `drive` (n channels, the rig's rate) and returns the recorded response (m channels,
  // same length and rate). Throws on a fault; a drive that was refused is not played.
  virtual signal::TimeHistory play(const signal::TimeHistory& drive) = 0;
  virtual Eigen::Index drive_channels() const = 0;
  virtual Eigen::Index response_channels() const = 0;
  virtual double sample_rate() const = 0;
  virtual std::string describe() const = 0;
};

}  // namespace rigdrive::control
