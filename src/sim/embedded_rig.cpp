#include "rigdrive/sim/embedded_rig.hpp"

#include "rigdrive/can/in_process_bus.hpp"
#include "rigdrive/can/playback_session.hpp"
#include "rigdrive/sim/rig_nodes.hpp"
#include "rigdrive/sim/trailer.hpp"

#include <cstdint>
#include <stdexcept>
#include <thread>

namespace rigdrive::sim {
namespace {

// Destroyed in reverse: the nodes' thread is stopped and joined before the nodes and their bus go.
struct EmbeddedTrailer {
  can::InProcessBus bus{"inproc-sim"};
  std::unique_ptr<can::Bus> node_bus;
  std::unique_ptr<RigNodes> nodes;
  std::jthread thread;
};

}  // namespace

can::RigBus embedded_trailer(const rig::RigConfig& rig) {
  TrailerParams params;
  params.sample_rate_hz = rig.sample_rate_hz;
  auto plant = std::make_unique<TrailerAxle>(params);
  if (static_cast<int>(rig.actuators.size()) != plant->actuators() ||
      static_cast<int>(rig.responses.size()) != plant->responses()) {
    throw std::runtime_error("--sim plays the trailer axle: the configuration must have 2 actuators and 2 responses");
  }
  auto sim = std::make_shared<EmbeddedTrailer>();
  can::RigBus out;
  out.host = sim->bus.open(can::host_filters());
  sim->node_bus = sim->bus.open(RigNodes::filters());
  out.answers_in_process = true;
  out.heartbeat_slack = std::chrono::nanoseconds(static_cast<std::int64_t>((rig.lockstep_timeout_s + 1.0) * 1e9));
  NodeConfig nc;
  nc.scale_m = rig.actuators[0].scale_m;
  nc.host_heartbeat_timeout += out.heartbeat_slack;
  sim->nodes = std::make_unique<RigNodes>(std::move(plant), *sim->node_bus, nc);
  sim->thread = std::jthread([nodes = sim->nodes.get()](std::stop_token s) { nodes->run(s); });
  out.keep_alive = std::move(sim);
  return out;
}

}  // namespace rigdrive::sim
