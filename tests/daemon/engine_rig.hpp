#pragma once
// A simulated trailer rig on the in-process bus with the daemon's engine in front of it, for the
// end-to-end tests: the nodes (sim/) run on their own thread, the test thread plays the RT loop.

#include "trailer_rig.hpp"

#include "rigdrive/can/in_process_bus.hpp"
#include "rigdrive/daemon/playback_engine.hpp"
#include "rigdrive/daemon/recorder.hpp"
#include "rigdrive/rig/drive_check.hpp"
#include "rigdrive/sim/rig_nodes.hpp"
#include "rigdrive/sim/trailer.hpp"

#include <cmath>
#include <memory>
#include <thread>
#include <vector>

namespace rigdrive::test {

// A smooth two-tone drive of `seconds`, starting and ending near 0, opposite on the two sides.
inline signal::TimeHistory smooth_drive(double seconds, double amplitude_m = 0.01) {
  const double fs = 204.8;
  const auto n = static_cast<Eigen::Index>(std::lround(seconds * fs));
  signal::TimeHistory d({{"LEFT_Z", "m"}, {"RIGHT_Z", "m"}}, fs, n);
  for (Eigen::Index k = 0; k < n; ++k) {
    const double t = static_cast<double>(k) / fs;
    const double taper = std::sin(3.141592653589793 * static_cast<double>(k) / static_cast<double>(n - 1));
    d(k, 0) = amplitude_m * taper * (std::sin(2 * 3.141592653589793 * 1.5 * t) + 0.3 * std::sin(2 * 3.141592653589793 * 4.0 * t));
    d(k, 1) = -0.7 * d(k, 0);
  }
  return d;
}

struct EngineRig {
  explicit EngineRig(rig::RigConfig rig_config = trailer_rig(), sim::NodeConfig nodes_config = {})
      : rig(std::move(rig_config)),
        host(bus.open(can::host_filters())),
        node_bus(bus.open(sim::RigNodes::filters())),
        nodes(std::make_unique<sim::TrailerAxle>(sim::TrailerParams{}), *node_bus, nodes_config),
        session(*host, daemon::session_config(rig)),
        records(8192),
        telemetry(8192),
        faults(64),
        engine(rig, session, &records, &telemetry, &faults),
        thread([this](std::stop_token s) { nodes.run(s); }) {}
  ~EngineRig() {
    thread.request_stop();
    thread.join();
  }

  // Ticks until the recorder completes (or max_ticks), feeding it from the hand-off.
  void run_until_recorded(daemon::Recorder& recorder, int max_ticks, const std::function<void(int)>& each_tick = {}) {
    for (int t = 0; t < max_ticks && !recorder.finished(); ++t) {
      if (each_tick) each_tick(t);
      engine.tick();
      daemon::TickRecord r;
      while (records.pop(r)) recorder.add(r);
    }
  }
  std::vector<daemon::FaultEvent> drain_faults() {
    std::vector<daemon::FaultEvent> out;
    daemon::FaultEvent e;
    while (faults.pop(e)) out.push_back(e);
    return out;
  }

  rig::RigConfig rig;
  can::InProcessBus bus{"inproc-daemon"};
  std::unique_ptr<can::Bus> host;
  std::unique_ptr<can::Bus> node_bus;
  sim::RigNodes nodes;
  can::PlaybackSession session;
  rt::Handoff<daemon::TickRecord> records;
  rt::Handoff<daemon::TickRecord> telemetry;
  rt::Handoff<daemon::FaultEvent> faults;
  daemon::PlaybackEngine engine;
  std::jthread thread;
};

}  // namespace rigdrive::test
