#pragma once
// The control socket's protocol: a Unix stream socket carrying lines of text (UTF-8, '\n'
// terminated, at most 4096 bytes) and, where a line announces it, a blob of raw bytes.
//
//   client                          daemon
//   status                          status key=value ... (one line)
//   limits                          limits rate_hz=... actuator=... (daemon/limits_reply.hpp)
//   stop | estop | reset | disarm   ok <what> | refused <why>
//   play <n>  + n bytes (RPC III)   refused <why>            (drive checks failed, busy, ...)
//                                   progress <i> <n> <STATE> (every ~100 ms while playing)
//                                   done <ok|fault|stopped> lost=<k> ...
//                                   file <m> + m bytes       (the recorded response, RPC III)
//
// The drive travels over the socket, and the recording back, so neither side needs the other's
// file permissions (the daemon's unit has ProtectSystem=strict). Motion commands come only this
// way, and only from the peers peer_allowed() accepts.

#include <sys/types.h>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace rigdrive::daemon {

inline constexpr std::size_t max_line_bytes = 4096;
inline constexpr std::size_t max_blob_bytes = std::size_t{1} << 30;  // 1 GiB: hours of a big rig

// One connected socket with a read buffer. Blocking I/O (non-RT threads only). Throws
// std::runtime_error on I/O errors and protocol violations; read_line returns nullopt at EOF.
class LineChannel {
 public:
  explicit LineChannel(int fd) : fd_(fd) {}
  ~LineChannel();
  LineChannel(const LineChannel&) = delete;
  LineChannel& operator=(const LineChannel&) = delete;

  int fd() const { return fd_; }
  void send_line(const std::string& line);
  void send_blob(const std::vector<std::uint8_t>& bytes);  // the bytes only; announce them first
  std::optional<std::string> read_line();
  std::vector<std::uint8_t> read_blob(std::size_t bytes);

 private:
  int fd_;
  std::string buffer_;
};

struct PeerCredentials {
  pid_t pid = 0;
  uid_t uid = 0;
  gid_t gid = 0;
  std::vector<gid_t> groups;  // supplementary groups (from /proc/<pid>/status)
};
// SO_PEERCRED of a connected Unix socket, with the peer's supplementary groups.
PeerCredentials peer_credentials(int fd);
// Root, the daemon's own user, and members of `group` (primary or supplementary) may command.
bool peer_allowed(const PeerCredentials& peer, gid_t group, uid_t daemon_uid);

// Parses "key=value key=value" of a status line into pairs (in order).
std::vector<std::pair<std::string, std::string>> parse_fields(const std::string& line);

}  // namespace rigdrive::daemon
