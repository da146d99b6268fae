// rigdrived: the rig PC's service. Plays drives to the actuator controllers in real time, records
// the responses, publishes telemetry over LCM, and keeps the rig safe (see include/rigdrive/daemon).
// Runs under systemd (config/rigdrive.service, Type=notify) or by hand.

#include "rigdrive/rig/rig_config_file.hpp"
#include "rigdrive/daemon/daemon.hpp"
#include "rigdrive/sim/embedded_rig.hpp"

#include <CLI/CLI.hpp>

#include <csignal>
#include <iostream>

namespace {
rigdrive::daemon::Daemon* g_daemon = nullptr;
extern "C" void on_signal(int) {
  if (g_daemon != nullptr) g_daemon->request_shutdown();
}
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"rigdrived: real-time drive playback for servo-hydraulic road simulators"};
  app.set_version_flag("--version", std::string("rigdrived ") + RIGDRIVE_VERSION);
  std::string config_path = "/etc/rigdrive/rigdrive.toml";
  bool sim = false;
  bool no_lcm = false;
  bool no_mlock = false;
  bool any_user = false;
  std::string socket_override;
  std::string recording_override;
  app.add_option("-c,--config", config_path, "configuration file")->capture_default_str();
  app.add_flag("--sim", sim,
               "play to the simulated trailer on an in-process bus instead of CAN (demo, tests); waits for the "
               "simulator's answers (lockstep) so that a busy machine loses no samples");
  app.add_flag("--no-lcm", no_lcm, "keep telemetry in memory instead of publishing over LCM");
  app.add_flag("--no-mlock", no_mlock, "do not lock memory (sanitizer builds)");
  app.add_flag("--any-user", any_user, "accept control connections from every local user (tests only)");
  app.add_option("--socket", socket_override, "control socket path (overrides control.socket)");
  app.add_option("--recording-dir", recording_override,
                 "directory for the streamed recordings (overrides recording.directory)");
  CLI11_PARSE(app, argc, argv);
  try {
    rigdrive::daemon::DaemonOptions o;
    o.rig = rigdrive::rig::load_rig_config(config_path);
    if (!socket_override.empty()) o.rig.socket_path = socket_override;
    if (!recording_override.empty()) o.rig.recording_dir = recording_override;
    if (sim) o.open_bus = rigdrive::sim::embedded_trailer;
    o.use_lcm = !no_lcm;
    o.lock_memory = !no_mlock;
    o.socket_group_check = !any_user;
    rigdrive::daemon::Daemon daemon(o);
    g_daemon = &daemon;
    struct sigaction sa {};
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    // Every signal that would otherwise end the process mid-play ramps out instead: SIGHUP (a
    // closed terminal, or a reload by habit; the configuration is read only at start), SIGINT
    // (Ctrl-C), SIGQUIT (Ctrl-\, which would also dump core), SIGTERM (systemctl stop).
    for (const int sig : {SIGTERM, SIGINT, SIGHUP, SIGQUIT}) sigaction(sig, &sa, nullptr);
    std::signal(SIGPIPE, SIG_IGN);
    daemon.start();
    const int rc = daemon.run();
    g_daemon = nullptr;
    return rc;
  } catch (const std::exception& e) {
    std::cerr << "rigdrived: error: " << e.what() << "\n";
    return 1;
  }
}
