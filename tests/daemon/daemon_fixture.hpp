#pragma once
// rigdrived in-process for the socket tests: options for a daemon with the embedded simulated
// trailer (lockstep pacing, memory telemetry, any local user, its own socket and recording
// directory per tag), and a drive as the bytes a client sends.

#include "engine_rig.hpp"

#include "rigdrive/daemon/daemon.hpp"
#include "rigdrive/io/rpc3.hpp"
#include "rigdrive/link/control_client.hpp"
#include "rigdrive/sim/embedded_rig.hpp"

#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <memory>
#include <string>
#include <thread>
#include <vector>

namespace rigdrive::test {

inline std::string recording_dir(const std::string& tag) {
  return (std::filesystem::temp_directory_path() / ("rigdrive-test-rec-" + tag + "-" + std::to_string(::getpid()))).string();
}

inline daemon::DaemonOptions daemon_options(const std::string& tag) {
  daemon::DaemonOptions o;
  // Lockstep: exact whatever the machine load (the realtime guarantee has its own test).
  o.rig = trailer_rig(rig::Pacing::lockstep);
  o.rig.rt_priority = 80;
  o.rig.socket_path = "/tmp/rigdrive-test-" + tag + "-" + std::to_string(::getpid()) + ".sock";
  o.rig.recording_dir = recording_dir(tag);
  o.open_bus = sim::embedded_trailer;
  o.use_lcm = false;
  o.lock_memory = false;
  o.socket_group_check = false;
  return o;
}

// The trailer rig as config/rigdrive.toml has it, with short ramps and the given pacing
// ("realtime" or "lockstep"): the configuration file a rigdrived process of a test reads.
inline std::string trailer_rig_toml(const std::string& pacing) {
  return R"(
[playback]
sample_rate_hz = 204.8
ramp_in_s = 0.25
ramp_out_s = 0.25
pacing = ")" + pacing + R"("
[[actuator]]
name = "LEFT_Z"
node = 1
stroke_min_m = -0.08
stroke_max_m = 0.08
[[actuator]]
name = "RIGHT_Z"
node = 2
stroke_min_m = -0.08
stroke_max_m = 0.08
[[response]]
name = "SPINDLE_L_AZ"
unit = "m/s^2"
channel = 1
[[response]]
name = "SPINDLE_R_AZ"
unit = "m/s^2"
channel = 2
)";
}

inline std::vector<std::uint8_t> drive_bytes(const signal::TimeHistory& d) {
  io::Rpc3WriteOptions w;
  w.floating_point = true;
  w.date = "";
  return io::encode_rpc3(d, w);
}

// A client of a daemon starting in another process: connects once its socket answers (5 s at most).
inline std::unique_ptr<link::ControlClient> client_when_up(const std::string& socket_path) {
  for (int i = 0; i < 500; ++i) {
    try {
      return std::make_unique<link::ControlClient>(socket_path);
    } catch (const std::exception&) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  }
  return nullptr;
}

}  // namespace rigdrive::test
