#pragma once
// rigdrived assembled: the CAN bus (SocketCAN, or whatever bus the caller opens: rigdrived --sim
// and the tests pass sim::embedded_trailer), the CAN session, the playback engine on the RT loop, and the non-RT
// threads around it:
//   recorder   woken by the RT loop: feeds the running play job (play_job.hpp), hands the RT
//              side's request outcomes to the waiting clients (request_board.hpp), logs faults
//   telemetry  woken by the RT loop: publishes samples, status and faults (LCM)
//   control    control_server.hpp: the Unix socket (claimed, never taken over), peer credentials,
//              at most max_clients at once, each on a small thread joined when it hangs up
//   main       watchdog (WATCHDOG=1 only while the RT loop really ticks), STATUS=, shutdown
// Every answer to stop, estop, reset and to a play's arm comes from the RT loop's outcome for that
// request's id; no outcome within the answer timeout is answered "timeout no answer from the
// real-time loop in N ms (state X)", never "ok".
// Shutdown (SIGTERM, SIGINT, SIGHUP, SIGQUIT, request_shutdown): a playback in progress ramps out
// first, its recording is finished and sent, then the threads stop and the process exits 0.

#include "rigdrive/can/rig_bus.hpp"
#include "rigdrive/rig/rig_config.hpp"

#include <chrono>
#include <cstddef>
#include <functional>
#include <iosfwd>
#include <memory>
#include <string>

namespace rigdrive::telemetry {
class MemoryPublisher;
}

namespace rigdrive::daemon {

struct DaemonOptions {
  rig::RigConfig rig;
  // Opens the rig's bus at start(); empty: SocketCAN on rig.can_interface. rigdrived --sim passes
  // sim::embedded_trailer (the simulated trailer on an in-process bus).
  std::function<can::RigBus(const rig::RigConfig&)> open_bus;
  bool lock_memory = true;    // mlockall for the RT loop
  bool use_lcm = true;        // false: telemetry kept in memory (tests, machines without multicast)
  bool socket_group_check = true;  // false: any local user (tests without the group)
  // How long a client waits for the RT loop's word on a request; 0: four of the slowest ticks
  // the pacing allows, at least 1 s.
  std::chrono::milliseconds answer_timeout{0};
  int max_clients = 16;  // control connections served at once
  // A client that reads nothing for this long is dropped (its play goes on and is recorded).
  std::chrono::milliseconds send_stall_limit{5000};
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
  // Tests: the RT loop keeps its clock but skips the engine (a stalled loop, as the non-RT side
  // sees it). Only after start().
  void hold_rt_loop_for_test(bool held);
  std::size_t control_clients() const;
  const std::string& socket_path() const;
  // The in-memory telemetry when use_lcm is false (nullptr otherwise).
  telemetry::MemoryPublisher* memory_telemetry();

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace rigdrive::daemon
