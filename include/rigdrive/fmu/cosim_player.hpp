#pragma once
// Plays drives through a co-simulation FMU as a rig plays them, with the protocol's timing.
//
// Timing. On the rig (PROTOCOL.md) the response of tick t is sampled at SYNC(t), before
// COMMAND(t) is latched; the command then holds until SYNC(t+1). An FMI 2.0 co-simulation slave
// holds its inputs over a communication step, and its outputs at a communication point are those
// of the state reached by the step that ended there. So each tick is
//     response(t) = fmi2GetReal(outputs)      at t * T, before anything of tick t is set
//     fmi2SetReal(inputs, drive(t))
//     fmi2DoStep  N times, h = T / N          the command held over the whole period
// where T is the rig's period and N = steps_per_tick. An FMU whose outputs feed through from its
// inputs would, in the FMU's own convention (set, then get), report y(t, u(t)); sampled before
// the set it reports y(t, u(t-1)), which is what the rig's sensors see. The response of tick 0 is
// the FMU's state after initialization with its inputs at their start values (the hold
// position). Communication points are computed as k * h, not summed, so that long drives do not
// drift.
//
// Each play starts from rest: the first play instantiates the FMU, every later one calls
// fmi2Reset (an FMU that cannot reset is an error), then fmi2SetupExperiment(0, L T), the
// parameters' start values, initialization, the steps, fmi2Terminate. After a failed call the
// instance is freed, and the next play instantiates the FMU anew.
//
// Channels. `inputs` name the FMU's Real inputs of the drive channels, `outputs` its Real
// outputs that are the response channels (named after them, with their units); empty lists take
// every Real input or output in the model description's order. A drive whose channel names are
// all among the inputs is mapped by name (any order); one whose names are none of them (the
// campaign's generated "DRIVE1", ...) is mapped by position; a mixture is an error.

#include "rigdrive/fmu/fmu.hpp"
#include "rigdrive/fmu/player_setup.hpp"
#include "rigdrive/signal/time_history.hpp"

#include <filesystem>
#include <memory>
#include <span>
#include <string>
#include <vector>

namespace rigdrive::fmu {

class CosimPlayer {
 public:
  // Loads the FMU and checks every name of `setup` against it; throws FmuError.
  CosimPlayer(const std::filesystem::path& fmu_file, PlayerSetup setup);
  ~CosimPlayer();

  // The response to `drive` (its rate the rig's, one channel per input), from rest.
  signal::TimeHistory play(const signal::TimeHistory& drive);

  // The same tick by tick, for a caller that is the rig's nodes itself (rigdrive-sim --fmu):
  // start() brings the FMU to rest (instantiated or reset, initialized) for `ticks` ticks (0: no
  // stop time); then per tick sample() the responses, and advance() with the tick's command (in
  // the order of input_channels()). Not real-time safe: the FMU's calls may take any time.
  void start(Eigen::Index ticks);
  void sample(std::span<double> responses);
  void advance(std::span<const double> command);

  Eigen::Index drive_channels() const { return static_cast<Eigen::Index>(inputs_.size()); }
  Eigen::Index response_channels() const { return static_cast<Eigen::Index>(outputs_.size()); }
  double sample_rate() const { return rate_; }
  int steps_per_tick() const { return setup_.steps_per_tick; }
  const std::vector<signal::ChannelInfo>& input_channels() const { return input_info_; }
  const std::vector<signal::ChannelInfo>& output_channels() const { return output_info_; }
  const Fmu& fmu() const { return *fmu_; }
  // The messages the FMU logged in the last play.
  const std::vector<std::string>& last_log() const;
  std::string describe() const;

 private:
  // Drive channel c -> index into inputs_.
  std::vector<std::size_t> map_drive(const signal::TimeHistory& drive) const;

  PlayerSetup setup_;
  std::unique_ptr<Fmu> fmu_;
  std::unique_ptr<Instance> instance_;
  double rate_ = 0;
  std::vector<fmi2ValueReference> inputs_, outputs_, parameters_;
  std::vector<double> parameter_values_;
  std::vector<signal::ChannelInfo> input_info_, output_info_;
  long long steps_done_ = 0;  // communication steps since start()
};

}  // namespace rigdrive::fmu
