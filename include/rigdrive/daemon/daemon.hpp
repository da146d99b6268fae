#pragma once
// rigdrived assembled: the CAN bus (SocketCAN, or an in-process bus with the simulated trailer
// for demos and tests), the CAN session, the playback engine on the RT loop, and the non-RT
// threads around it:
//   recorder   consumes the RT loop's records, feeds the running play job, logs faults
//   telemetry  consumes its own copy of the records, publishes samples, status and faults (LCM)
//   control    accepts connections on the Unix socket (peer credentials checked), one thread each
//   main       watchdog (WATCHDOG=1 only while the RT loop really ticks), STATUS=, shutdown
// Shutdown (SIGTERM, SIGINT, request_shutdown): a playback in progress ramps out first, its
// recording is finished and sent, then the threads stop and the process exits 0.

#include "rigdrive/daemon/rig_config.hpp"

#include <iosfwd>
#include <memory>
#include <string>

namespace rigdrive::telemetry {
class MemoryPublisher;
}

namespace rigdrive::daemon {

struct DaemonOptions {
  RigConfig rig;
  bool embedded_sim = false;  // in-process bus with the simulated trailer (rigdrive-sim's plant)
  bool lock_memory = true;    // mlockall for the RT loop
  bool use_lcm = true;        // false: telemetry kept in memory (tests, machines without multicast)
  bool socket_group_check = true;  // false: any local user (tests without the group)
};

class Daemon {
 public:
  explicit Daemon(DaemonOptions options);
  ~Daemon();
  Daemon(const Daemon&) = delete;
  Daemon& operator=(const Daemon&) = delete;

  // Opens the bus, runs the LCM self-test, starts the RT loop and the threads, binds the socket,
  // then notifies READY. Throws std::runtime_error with what to fix.
  void start();
  // Until shutdown is requested: watchdog, STATUS=. Then ramps out, finishes, stops everything.
  // Returns the process exit code.
  int run();
  // Async-signal-safe.
  void request_shutdown() noexcept;

  std::string status_line() const;
  const std::string& socket_path() const;
  // The in-memory telemetry when use_lcm is false (nullptr otherwise).
  telemetry::MemoryPublisher* memory_telemetry();

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace rigdrive::daemon
