#include "rigdrive/campaign/fmu_rig.hpp"

#include "rigdrive/io/rpc3.hpp"

namespace rigdrive::campaign {

namespace {

// The channel names of `file` when every one is a Real variable of that causality, else none.
std::vector<std::string> names_from(const std::filesystem::path& file, const fmu::ModelDescription& md, fmu::Causality causality) {
  if (file.empty() || !std::filesystem::exists(file)) return {};
  const signal::TimeHistory th = io::read_rpc3(file.string()).history;
  std::vector<std::string> names;
  for (const signal::ChannelInfo& info : th.channel_infos()) {
    const fmu::ScalarVariable* v = md.find(info.name);
    if (v == nullptr || v->type != fmu::VariableType::real || v->causality != causality) return {};
    names.push_back(info.name);
  }
  return names;
}

fmu::PlayerSetup with_file_names(const std::filesystem::path& fmu_file, fmu::PlayerSetup setup,
                                 const std::filesystem::path& names_drive, const std::filesystem::path& names_target) {
  if ((setup.inputs.empty() && !names_drive.empty()) || (setup.outputs.empty() && !names_target.empty())) {
    const fmu::ModelDescription md = fmu::read_model_description(fmu_file);
    if (setup.inputs.empty()) setup.inputs = names_from(names_drive, md, fmu::Causality::input);
    if (setup.outputs.empty()) setup.outputs = names_from(names_target, md, fmu::Causality::output);
  }
  return setup;
}

}  // namespace

FmuRig::FmuRig(const std::filesystem::path& fmu_file, fmu::PlayerSetup setup, const std::filesystem::path& names_drive,
               const std::filesystem::path& names_target)
    : player_(fmu_file, with_file_names(fmu_file, std::move(setup), names_drive, names_target)) {}

signal::TimeHistory FmuRig::play(const signal::TimeHistory& drive) {
  signal::TimeHistory response = player_.play(drive);
  ++plays_;
  return response;
}

}  // namespace rigdrive::campaign
