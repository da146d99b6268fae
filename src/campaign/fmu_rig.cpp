#include "rigdrive/campaign/fmu_rig.hpp"

namespace rigdrive::campaign {

FmuRig::FmuRig(const std::filesystem::path& fmu_file, fmu::PlayerSetup setup) : player_(fmu_file, std::move(setup)) {}

signal::TimeHistory FmuRig::play(const signal::TimeHistory& drive) {
  signal::TimeHistory response = player_.play(drive);
  ++plays_;
  return response;
}

}  // namespace rigdrive::campaign
