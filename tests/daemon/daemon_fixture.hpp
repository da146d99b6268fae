#pragma once
// rigdrived in-process for the socket tests: options for a daemon with the embedded simulated
// trailer (lockstep pacing, memory telemetry, any local user, its own socket and recording
// directory per tag), and a drive as the bytes a client sends.

#include "engine_rig.hpp"

#include "rigdrive/daemon/daemon.hpp"
#include "rigdrive/io/rpc3.hpp"

#include <unistd.h>

#include <filesystem>
#include <string>
#include <vector>

namespace rigdrive::test {

inline std::string recording_dir(const std::string& tag) {
  return (std::filesystem::temp_directory_path() / ("rigdrive-test-rec-" + tag + "-" + std::to_string(::getpid()))).string();
}

inline daemon::DaemonOptions daemon_options(const std::string& tag) {
  daemon::DaemonOptions o;
  // Lockstep: exact whatever the machine load (the realtime guarantee has its own test).
  o.rig = trailer_rig(daemon::Pacing::lockstep);
  o.rig.rt_priority = 80;
  o.rig.socket_path = "/tmp/rigdrive-test-" + tag + "-" + std::to_string(::getpid()) + ".sock";
  o.rig.recording_dir = recording_dir(tag);
  o.embedded_sim = true;
  o.use_lcm = false;
  o.lock_memory = false;
  o.socket_group_check = false;
  return o;
}

inline std::vector<std::uint8_t> drive_bytes(const signal::TimeHistory& d) {
  io::Rpc3WriteOptions w;
  w.floating_point = true;
  w.date = "";
  return io::encode_rpc3(d, w);
}

}  // namespace rigdrive::test
