#pragma once
// The control socket's protocol: a Unix stream socket carrying lines of text (UTF-8, '\n'
// terminated, at most 4096 bytes) and, where a line announces it, a blob of raw bytes.
//
//   client                          daemon
//   status                          status key=value ... (one line)
//   limits                          limits rate_hz=... actuator=... (limits_reply.hpp)
//   stop | estop | reset | disarm   ok <what> state=<STATE>  (the RT loop's word that it did it)
//                                   | refused <why> | timeout <why> (no word from the RT loop)
//   play <n>  + n bytes (RPC III)   refused <why>            (too large, drive checks, busy, ...)
//                                   progress <i> <n> <STATE> (every ~100 ms while playing)
//                                   warning channel=<name> ... (per response warning, daemon/fault_fields.hpp)
//                                   done <ok|fault|stopped> lost=<k> ... warnings=<w>
//                                   file <m> + m bytes       (the recorded response, RPC III)
//   schedule run <absolute path>    ok schedule started play=0 plays=N duration_s=... progress=...
//   schedule resume | schedule stop | refused <why>  (daemon/schedule_job.hpp; the schedule plays on
//                                   its own, its progress is in the status line)
// A play refused before its bytes were read (too large, bad line) ends the connection: the bytes
// that follow cannot be told from lines. The verbs and reply words: control_messages.hpp.
//
// The drive travels over the socket, and the recording back, so neither side needs the other's
// file permissions (the daemon's unit has ProtectSystem=strict). Motion commands come only this
// way, and only from the peers the daemon admits (daemon/peer_access.hpp).
//
// The part link/ is what both ends of the socket share (the daemon serves it; the CLI and the
// campaign's DaemonRig are its clients), so a client does not build on the daemon.

#include <chrono>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace rigdrive::link {

inline constexpr std::size_t max_line_bytes = 4096;
inline constexpr std::size_t max_blob_bytes = std::size_t{1} << 30;  // 1 GiB: hours of a big rig

// One connected socket with a read buffer. Blocking I/O (non-RT threads only). Throws
// std::runtime_error on I/O errors and protocol violations; read_line returns nullopt at EOF.
//
// With a send stall limit (the daemon's side), a send that makes no progress for that long throws
// SendStalled: a client that stops reading cannot hold the thread that writes to it.
class LineChannel {
 public:
  struct SendStalled : std::runtime_error {
    using std::runtime_error::runtime_error;
  };

  // `owns`: the channel closes the socket when it goes (false: its owner closes it).
  explicit LineChannel(int fd, bool owns = true) : fd_(fd), owns_(owns) {}
  ~LineChannel();
  LineChannel(const LineChannel&) = delete;
  LineChannel& operator=(const LineChannel&) = delete;

  int fd() const { return fd_; }
  // 0: sends wait as long as the peer takes (the client's side).
  void set_send_stall_limit(std::chrono::milliseconds limit) { send_stall_limit_ = limit; }
  void send_line(const std::string& line);
  void send_blob(const std::vector<std::uint8_t>& bytes);  // the bytes only; announce them first
  std::optional<std::string> read_line();
  // Reads `bytes` as they arrive: memory grows with what was received, not with what was
  // announced. Refuses more than max_blob_bytes.
  std::vector<std::uint8_t> read_blob(std::size_t bytes);

 private:
  void write_all(const void* data, std::size_t size);

  int fd_;
  bool owns_;
  std::string buffer_;
  std::chrono::milliseconds send_stall_limit_{0};
};

// Parses "key=value key=value" of a status line into pairs (in order).
std::vector<std::pair<std::string, std::string>> parse_fields(const std::string& line);
// The value of `key=` in a status or done line (its first, if given twice), "" when absent.
std::string field_value(const std::string& line, const std::string& key);

}  // namespace rigdrive::link
