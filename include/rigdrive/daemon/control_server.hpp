#pragma once
// The control socket's server: claims the socket path, accepts connections, checks each peer's
// credentials, and serves each admitted client on its own thread, at most max_clients at once.
// A finished client's thread is joined before the next connection is accepted, so a monitor that
// connects once a second for months costs nothing that stays (threads have small stacks: under
// mlockall every stack page is locked memory).
//
// The path is ours only if we made it: start() refuses a path where a live daemon answers, or one
// that is not a socket, and replaces only a stale socket nobody listens on; stop() unlinks the
// path only while it is still the socket we bound (same device and inode).

#include "rigdrive/link/control_protocol.hpp"

#include <sys/types.h>

#include <atomic>
#include <chrono>
#include <functional>
#include <list>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

namespace rigdrive::daemon {

struct ControlServerOptions {
  std::string socket_path;
  std::string group;          // may command (with root and the daemon's own user)
  bool group_check = true;    // false: every local user, socket mode 0666 (tests)
  int max_clients = 16;       // connections served at once; more are refused with the reason
  std::chrono::milliseconds send_stall_limit{5000};  // a client that reads nothing this long is dropped
};

class ControlServer {
 public:
  // Serves one admitted client until it hangs up (on the client's thread). Exceptions end the
  // connection and are logged.
  using Serve = std::function<void(link::LineChannel&)>;
  using Log = std::function<void(const std::string&)>;

  ControlServer(ControlServerOptions options, Serve serve, Log log);
  ~ControlServer();  // stop()
  ControlServer(const ControlServer&) = delete;
  ControlServer& operator=(const ControlServer&) = delete;

  // Claims and binds the socket (throws std::runtime_error saying what to fix); then listens.
  void bind();
  // Starts accepting (after bind).
  void start();
  // Stops accepting, hangs up on every client and joins their threads, removes our socket.
  void stop();

  std::size_t clients() const;
  const std::string& socket_path() const { return options_.socket_path; }

 private:
  struct Client;
  void accept_main();
  void serve_one(Client& c);
  void reap_finished();
  void release_path();

  ControlServerOptions options_;
  Serve serve_;
  Log log_;
  gid_t group_id_ = 0;
  int listen_fd_ = -1;
  dev_t socket_dev_ = 0;
  ino_t socket_ino_ = 0;
  bool bound_ = false;
  std::atomic<bool> stopping_{false};
  std::thread accept_thread_;
  mutable std::mutex clients_mutex_;
  std::list<std::unique_ptr<Client>> clients_;  // guarded by clients_mutex_
};

// Before binding `path`: throws when a live server answers there or when it is not a socket;
// removes a stale socket (connect refused). Exposed for the tests of the takeover rules.
void claim_socket_path(const std::string& path);

}  // namespace rigdrive::daemon
