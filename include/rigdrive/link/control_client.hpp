#pragma once
// The client side of the control socket (the `rigdrive` CLI's status, play, stop, estop, reset).
// Blocking, non-RT. Errors throw std::runtime_error with what to do (daemon not running, not in
// the group, ...).

#include "rigdrive/link/control_protocol.hpp"

#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace rigdrive::link {

inline constexpr const char* default_socket_path = "/run/rigdrive/control.sock";

class ControlClient {
 public:
  explicit ControlClient(const std::string& socket_path = default_socket_path);
  // One request line, one reply line ("status ...", "ok ...", "refused ...", "timeout ...").
  std::string request(const std::string& line);

  struct PlayResult {
    bool refused = false;             // not played: refused, or no word from the RT loop in time
    std::string reply;                // "refused ...", "timeout ..." or the "done ..." line
    std::vector<std::string> warnings;  // the "warning ..." lines (response warnings), in order
    std::vector<std::uint8_t> file;   // the recorded response, RPC III bytes
  };
  // Sends the drive file's bytes, calls `progress(index, samples, state)` for each progress line.
  PlayResult play(const std::vector<std::uint8_t>& drive_rpc3,
                  const std::function<void(long long, long long, const std::string&)>& progress = {});

 private:
  std::unique_ptr<LineChannel> channel_;
};

}  // namespace rigdrive::link
