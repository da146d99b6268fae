// `rigdrive status | stop | estop | reset`: one request to rigdrived over its control socket.
// status says it in sentences (status_sentence.hpp), or with --key-value as the daemon's line.
// Exit 0 only on the RT loop's word that it was done ("ok ..."); a refusal or a timeout (no
// answer from the real-time loop) exits 1 with the daemon's line.

#include "command.hpp"
#include "status_sentence.hpp"

#include "rigdrive/link/control_client.hpp"
#include "rigdrive/link/control_messages.hpp"

#include <iostream>
#include <memory>

namespace {

using rigdrive::link::ControlClient;
using rigdrive::link::ReplyWord;
using rigdrive::link::Verb;

rigdrive::cli::Setup simple(Verb verb) {
  return [verb](CLI::App& sub) -> rigdrive::cli::Runner {
    auto socket = std::make_shared<std::string>(rigdrive::link::default_socket_path);
    auto key_value = std::make_shared<bool>(false);
    sub.add_option("--socket", *socket, "rigdrived's control socket")->capture_default_str();
    if (verb == Verb::status) {
      sub.add_flag("--key-value", *key_value,
                   "print the daemon's status line (status state= tick= ... last_fault= ...), for scripts, "
                   "instead of sentences");
    }
    return [socket, key_value, verb]() {
      ControlClient client(*socket);
      const std::string reply = client.request(rigdrive::link::format_request({verb, 0, {}}));
      const ReplyWord word = rigdrive::link::reply_word(reply);
      if (verb == Verb::status && word == ReplyWord::status) {
        std::cout << (*key_value ? reply : rigdrive::cli::status_sentence(reply)) << "\n";
        return 0;
      }
      std::cout << reply << "\n";
      return word == ReplyWord::ok ? 0 : 1;
    };
  };
}

}  // namespace

RIGDRIVE_SUBCOMMAND("status", "Show rigdrived's state, counters and RT timing", simple(Verb::status));
RIGDRIVE_SUBCOMMAND("stop", "Stop the playback: ramp out to hold, then disable", simple(Verb::stop));
RIGDRIVE_SUBCOMMAND("estop", "Emergency stop: the nodes perform their fault reaction at once", simple(Verb::estop));
RIGDRIVE_SUBCOMMAND("reset", "Acknowledge a latched FAULT (back to IDLE)", simple(Verb::reset));
