// `rigdrive status | stop | estop | reset`: one request to rigdrived over its control socket.

#include "command.hpp"

#include "rigdrive/daemon/control_client.hpp"

#include <iostream>
#include <memory>

namespace {

using rigdrive::daemon::ControlClient;

rigdrive::cli::Setup simple(const char* request) {
  return [request](CLI::App& sub) -> rigdrive::cli::Runner {
    auto socket = std::make_shared<std::string>(rigdrive::daemon::default_socket_path);
    sub.add_option("--socket", *socket, "rigdrived's control socket")->capture_default_str();
    return [socket, request]() {
      ControlClient client(*socket);
      const std::string reply = client.request(request);
      if (reply.rfind("status ", 0) == 0) {
        for (const auto& [k, v] : rigdrive::daemon::parse_fields(reply)) std::cout << k << ": " << v << "\n";
        return 0;
      }
      std::cout << reply << "\n";
      return reply.rfind("ok", 0) == 0 ? 0 : 1;
    };
  };
}

}  // namespace

RIGDRIVE_SUBCOMMAND("status", "Show rigdrived's state, counters and RT timing", simple("status"));
RIGDRIVE_SUBCOMMAND("stop", "Stop the playback: ramp out to hold, then disable", simple("stop"));
RIGDRIVE_SUBCOMMAND("estop", "Emergency stop: the nodes perform their fault reaction at once", simple("estop"));
RIGDRIVE_SUBCOMMAND("reset", "Acknowledge a latched FAULT (back to IDLE)", simple("reset"));
