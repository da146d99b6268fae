// rigdrive-sim: plays the rig's nodes (N actuator controllers and the response DAQ) on a CAN
// interface, with a plant model behind them, exactly as PROTOCOL.md says. For rig engineers
// without a rig, for CI (tests/vm runs it on vcan0), and for fault drills.
//
//   rigdrive-sim --interface vcan0 --config config/sim-trailer.toml
//   rigdrive-sim --interface vcan0 --config config/sim-corners.toml --plant corners
//   rigdrive-sim --interface vcan0 --config config/sim-trailer.toml --fault corrupt=0.01 --fault silent=2000:2
//   rigdrive-sim --interface vcan0 --config config/sim-trailer.toml --fmu vehicle.fmu --parameter body_mass=650
//
// Runs until SIGINT/SIGTERM (or --duration), then prints its counters.

#include "fmu_plant.hpp"

#include "rigdrive/can/socketcan_bus.hpp"
#include "rigdrive/sim/rig_nodes.hpp"
#include "rigdrive/sim/sim_config.hpp"

#include <CLI/CLI.hpp>

#include <csignal>
#include <cstdio>
#include <ctime>
#include <exception>
#include <filesystem>
#include <stdexcept>
#include <thread>

namespace {

void print_counters(const rigdrive::sim::NodeCounters& c, const rigdrive::can::Bus& bus) {
  const rigdrive::can::BusStatistics s = bus.statistics();
  std::fprintf(stderr,
               "rigdrive-sim: %llu SYNC, %llu commands accepted, %llu bad, %llu missing; %llu answers "
               "sent, %llu dropped and %llu corrupted by fault injection; %llu EMCY, %llu heartbeats, "
               "%llu fault reactions; bus %s, %llu frames received, %llu dropped by the socket queue\n",
               static_cast<unsigned long long>(c.syncs.load()),
               static_cast<unsigned long long>(c.commands_accepted.load()),
               static_cast<unsigned long long>(c.bad_commands.load()),
               static_cast<unsigned long long>(c.missing_commands.load()),
               static_cast<unsigned long long>(c.answers_sent.load()),
               static_cast<unsigned long long>(c.answers_dropped.load()),
               static_cast<unsigned long long>(c.answers_corrupted.load()),
               static_cast<unsigned long long>(c.emcy_sent.load()),
               static_cast<unsigned long long>(c.heartbeats_sent.load()),
               static_cast<unsigned long long>(c.fault_reactions.load()),
               std::string(rigdrive::can::to_string(bus.state())).c_str(),
               static_cast<unsigned long long>(s.frames_received),
               static_cast<unsigned long long>(s.rx_dropped));
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"rigdrive-sim: the rig's actuator controllers and response DAQ, simulated on a CAN interface"};
  std::string interface = "vcan0";
  std::string config_path;
  std::string plant_kind;
  std::vector<std::string> faults;
  double duration_s = 0;
  bool linear = false;
  app.add_option("--interface,-i", interface, "CAN interface to serve (vcan0, can0, ...)")->capture_default_str();
  app.add_option("--config,-c", config_path, "simulator configuration (config/sim-trailer.toml)")->required();
  auto* plant_opt = app.add_option("--plant", plant_kind, "plant model, overrides the file's: trailer or corners")
      ->check(CLI::IsMember({"trailer", "corners"}));
  app.add_option("--fault", faults,
                 "fault injection, repeatable: drop=P, corrupt=P, delay=3ms, silent=TICK[:NODE], seed=N");
  auto* linear_opt = app.add_flag("--linear", linear, "use the plant's linearization (no liftoff, stops, saturation)");
  app.add_option("--duration", duration_s, "exit after this many seconds (0: run until SIGINT/SIGTERM)");
  std::string fmu_file;
  rigdrive::fmu::PlayerSetup fmu_setup;
  std::vector<std::string> fmu_parameters;
  auto* fmu_opt = app.add_option("--fmu", fmu_file,
                                 "serve this FMI 2.0 co-simulation FMU instead of the file's plant (its Real inputs are "
                                 "the actuators, its Real outputs the response channels; the file's [nodes] still apply)")
                      ->check(CLI::ExistingFile)
                      ->excludes(plant_opt)
                      ->excludes(linear_opt);
  app.add_option("--fmu-inputs", fmu_setup.inputs, "the FMU's inputs, one per actuator (default: all its Real inputs)")->needs(fmu_opt);
  app.add_option("--fmu-outputs", fmu_setup.outputs, "the FMU's outputs, the response channels (default: all its Real outputs)")->needs(fmu_opt);
  app.add_option("--rate", fmu_setup.sample_rate_hz, "the rig's rate with --fmu [Hz] (default: 1 / its DefaultExperiment stepSize)")->needs(fmu_opt);
  app.add_option("--steps-per-tick", fmu_setup.steps_per_tick, "FMU communication steps per tick, the command held")->needs(fmu_opt);
  app.add_option("--parameter", fmu_parameters, "an FMU parameter's start value, NAME=VALUE, repeatable")->needs(fmu_opt);
  CLI11_PARSE(app, argc, argv);

  try {
    rigdrive::sim::SimConfig config = rigdrive::sim::load_sim_config(config_path);
    for (const std::string& f : faults) rigdrive::sim::apply_fault_option(config.nodes.faults, f);
    if (linear) config.trailer.linear = config.corners.linear = true;
    std::unique_ptr<rigdrive::sim::Plant> plant;
    std::string plant_name = plant_kind.empty() ? config.plant : plant_kind;
    if (!fmu_file.empty()) {
      for (const std::string& p : fmu_parameters) {
        const auto eq = p.find('=');
        std::size_t used = 0;
        double value = 0;
        try {
          if (eq == std::string::npos || eq == 0) throw std::invalid_argument(p);
          value = std::stod(p.substr(eq + 1), &used);
        } catch (const std::exception&) {
          throw std::invalid_argument("--parameter " + p + ": give NAME=VALUE with a number");
        }
        if (used != p.size() - eq - 1) throw std::invalid_argument("--parameter " + p + ": give NAME=VALUE with a number");
        fmu_setup.parameters.emplace_back(p.substr(0, eq), value);
      }
      auto fmu_plant = std::make_unique<rigdrive::sim_app::FmuPlant>(fmu_file, fmu_setup);
      plant_name = "FMU " + std::filesystem::path(fmu_file).filename().string();
      plant = std::move(fmu_plant);
    } else {
      plant = rigdrive::sim::make_plant(config, plant_kind);
    }
    const int actuators = plant->actuators(), responses = plant->responses();
    const double rate = plant->sample_rate();

    // Block the stop signals before any thread starts, so only sigtimedwait below receives them.
    sigset_t stop_signals;
    sigemptyset(&stop_signals);
    sigaddset(&stop_signals, SIGINT);
    sigaddset(&stop_signals, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);

    rigdrive::can::SocketCanBus bus(
        rigdrive::can::SocketCanOptions{interface, rigdrive::sim::RigNodes::filters(), false, true, 1 << 20});
    rigdrive::sim::RigNodes nodes(std::move(plant), bus, config.nodes);
    std::fprintf(stderr, "rigdrive-sim: %s plant, %d actuators, %d response channels at %g Hz on %s\n",
                 plant_name.c_str(), actuators, responses, rate,
                 interface.c_str());
    std::jthread worker([&nodes](std::stop_token stop) { nodes.run(stop); });
    if (duration_s > 0) {
      timespec limit{};
      limit.tv_sec = static_cast<time_t>(duration_s);
      limit.tv_nsec = static_cast<long>((duration_s - static_cast<double>(limit.tv_sec)) * 1e9);
      sigtimedwait(&stop_signals, nullptr, &limit);
    } else {
      int sig = 0;
      sigwait(&stop_signals, &sig);
    }
    worker.request_stop();
    worker.join();
    print_counters(nodes.counters(), bus);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rigdrive-sim: %s\n", e.what());
    return 1;
  }
}
