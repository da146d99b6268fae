#include "rigdrive/fmu/cosim_player.hpp"

#include <array>
#include <cmath>
#include <sstream>

namespace rigdrive::fmu {

namespace {

constexpr std::array<Causality, 1> input_causality{Causality::input};
constexpr std::array<Causality, 1> output_causality{Causality::output};
constexpr std::array<Causality, 1> parameter_causality{Causality::parameter};

}  // namespace

CosimPlayer::CosimPlayer(const std::filesystem::path& fmu_file, PlayerSetup setup)
    : setup_(std::move(setup)), fmu_(std::make_unique<Fmu>(fmu_file)) {
  const std::string where = fmu_file.string() + ": ";
  if (setup_.steps_per_tick < 1) throw FmuError(where + "steps_per_tick must be 1 or more, is " + std::to_string(setup_.steps_per_tick));
  rate_ = setup_.sample_rate_hz;
  if (rate_ == 0) {
    if (!fmu_->description().default_step) {
      throw FmuError(where + "the FMU gives no DefaultExperiment stepSize: set the rig's sample rate (sample_rate_hz)");
    }
    rate_ = 1.0 / *fmu_->description().default_step;
  }
  if (!(rate_ > 0) || !std::isfinite(rate_)) throw FmuError(where + "the sample rate must be positive");
  const std::vector<std::string> inputs = setup_.inputs.empty() ? fmu_->real_names(Causality::input) : setup_.inputs;
  const std::vector<std::string> outputs = setup_.outputs.empty() ? fmu_->real_names(Causality::output) : setup_.outputs;
  if (inputs.empty()) throw FmuError(where + "the FMU has no Real inputs to drive");
  if (outputs.empty()) throw FmuError(where + "the FMU has no Real outputs to record");
  for (const std::string& name : inputs) {
    const ScalarVariable& v = fmu_->real_variable(name, input_causality, "input");
    inputs_.push_back(v.value_reference);
    input_info_.push_back({v.name, v.unit});
  }
  for (const std::string& name : outputs) {
    const ScalarVariable& v = fmu_->real_variable(name, output_causality, "output");
    outputs_.push_back(v.value_reference);
    output_info_.push_back({v.name, v.unit});
  }
  for (const auto& [name, value] : setup_.parameters) {
    const ScalarVariable& v = fmu_->real_variable(name, parameter_causality, "parameter");
    if (v.variability != Variability::fixed && v.variability != Variability::tunable) {
      throw FmuError(where + "parameter \"" + name + "\" is " + to_string(v.variability) + ", its start value cannot be set");
    }
    if (!std::isfinite(value)) throw FmuError(where + "parameter \"" + name + "\": the value is not finite");
    parameters_.push_back(v.value_reference);
    parameter_values_.push_back(value);
  }
}

CosimPlayer::~CosimPlayer() = default;

const std::vector<std::string>& CosimPlayer::last_log() const {
  static const std::vector<std::string> none;
  return instance_ ? instance_->log() : none;
}

std::vector<std::size_t> CosimPlayer::map_drive(const signal::TimeHistory& drive) const {
  const std::size_t n = inputs_.size();
  if (static_cast<std::size_t>(drive.channels()) != n) {
    throw FmuError(fmu_->file().string() + ": the drive has " + std::to_string(drive.channels()) + " channels, the FMU rig " +
                   std::to_string(n) + " inputs");
  }
  std::vector<std::size_t> map(n, n);
  std::size_t named = 0;
  for (std::size_t c = 0; c < n; ++c) {
    for (std::size_t i = 0; i < n; ++i) {
      if (drive.info(static_cast<Eigen::Index>(c)).name == input_info_[i].name) map[c] = i;
    }
    if (map[c] < n) ++named;
  }
  if (named == 0) {
    for (std::size_t c = 0; c < n; ++c) map[c] = c;
    return map;
  }
  for (std::size_t c = 0; c < n; ++c) {
    if (map[c] == n) {
      throw FmuError(fmu_->file().string() + ": drive channel \"" + drive.info(static_cast<Eigen::Index>(c)).name +
                     "\" is not one of the FMU rig's inputs, while other channels are named after them");
    }
    for (std::size_t d = 0; d < c; ++d) {
      if (map[d] == map[c]) throw FmuError(fmu_->file().string() + ": two drive channels are named \"" + input_info_[map[c]].name + "\"");
    }
  }
  return map;
}

void CosimPlayer::start(Eigen::Index ticks) {
  const double h = 1.0 / (rate_ * setup_.steps_per_tick);
  if (instance_) {
    instance_->clear_log();
    instance_->reset();
  } else {
    instance_ = std::make_unique<Instance>(*fmu_);
  }
  instance_->setup_experiment(0.0, static_cast<double>(ticks * setup_.steps_per_tick) * h);
  if (!parameters_.empty()) instance_->set_real(parameters_, parameter_values_);
  instance_->enter_initialization_mode();
  instance_->exit_initialization_mode();
  steps_done_ = 0;
}

void CosimPlayer::sample(std::span<double> responses) {
  if (!instance_) throw FmuError(fmu_->file().string() + ": sampled before start()");
  instance_->get_real(outputs_, responses);
}

void CosimPlayer::advance(std::span<const double> command) {
  if (!instance_) throw FmuError(fmu_->file().string() + ": advanced before start()");
  instance_->set_real(inputs_, command);
  const double h = 1.0 / (rate_ * setup_.steps_per_tick);
  for (int k = 0; k < setup_.steps_per_tick; ++k, ++steps_done_) {
    instance_->do_step(static_cast<double>(steps_done_) * h, h);
  }
}

signal::TimeHistory CosimPlayer::play(const signal::TimeHistory& drive) {
  if (std::abs(drive.sample_rate() - rate_) > 1e-9 * rate_) {
    std::ostringstream s;
    s << fmu_->file().string() << ": the drive is at " << drive.sample_rate() << " Hz, the FMU rig runs at " << rate_ << " Hz";
    throw FmuError(s.str());
  }
  const std::vector<std::size_t> map = map_drive(drive);
  const Eigen::Index samples = drive.samples();
  signal::TimeHistory response(output_info_, rate_, samples);
  std::vector<double> command(inputs_.size()), measured(outputs_.size());
  try {
    start(samples);
    for (Eigen::Index t = 0; t < samples; ++t) {
      sample(measured);
      for (std::size_t j = 0; j < measured.size(); ++j) response(t, static_cast<Eigen::Index>(j)) = measured[j];
      for (std::size_t c = 0; c < map.size(); ++c) command[map[c]] = drive(t, static_cast<Eigen::Index>(c));
      advance(command);
    }
    instance_->terminate();
  } catch (const FmuError&) {
    // An FMU that returned fmi2Error or fmi2Fatal may only be freed: the next play instantiates
    // a new one (the message already carries what it logged).
    instance_.reset();
    throw;
  }
  return response;
}

std::string CosimPlayer::describe() const {
  std::ostringstream s;
  const ModelDescription& md = fmu_->description();
  s << "FMU " << fmu_->file().filename().string() << " (" << md.model_name;
  if (!md.generation_tool.empty()) s << ", from " << md.generation_tool;
  s << "): " << inputs_.size() << " inputs, " << outputs_.size() << " outputs at " << rate_ << " Hz";
  if (setup_.steps_per_tick > 1) s << ", " << setup_.steps_per_tick << " communication steps per tick";
  return s.str();
}

}  // namespace rigdrive::fmu
