#include "rigdrive/daemon/control_server.hpp"

#include "rigdrive/daemon/peer_access.hpp"

#include <grp.h>
#include <poll.h>
#include <pthread.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <stdexcept>

namespace rigdrive::daemon {

namespace {

// Enough for a play job (RPC III decode, drive check, recorder set-up); a default thread stack
// is 8 MiB, all of it locked and resident under mlockall(MCL_FUTURE).
constexpr std::size_t client_stack_bytes = 512 * 1024;

sockaddr_un address(const std::string& path) {
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  if (path.size() >= sizeof addr.sun_path) throw std::runtime_error("control socket path too long: " + path);
  std::memcpy(addr.sun_path, path.c_str(), path.size() + 1);
  return addr;
}

}  // namespace

void claim_socket_path(const std::string& path) {
  struct stat st {};
  if (::lstat(path.c_str(), &st) != 0) {
    if (errno == ENOENT) return;
    throw std::runtime_error("control socket: cannot look at " + path + ": " + std::strerror(errno));
  }
  if (!S_ISSOCK(st.st_mode)) {
    throw std::runtime_error("control socket: " + path +
                             " exists and is not a socket; refusing to replace it (remove it, or set control.socket "
                             "or --socket to another path)");
  }
  const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) throw std::runtime_error(std::string("control socket: ") + std::strerror(errno));
  const sockaddr_un addr = address(path);
  const int rc = ::connect(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr);
  const int e = errno;
  ::close(fd);
  if (rc == 0) {
    throw std::runtime_error("control socket: another rigdrived answers on " + path +
                             "; refusing to take it over (stop that one first: rigdrive estop / systemctl stop rigdrive, "
                             "or give this one another --socket)");
  }
  if (e != ECONNREFUSED) {
    throw std::runtime_error("control socket: cannot tell whether a daemon serves " + path + ": " + std::strerror(e));
  }
  // A socket nobody listens on: left by a daemon that died. Ours to replace.
  if (::unlink(path.c_str()) != 0 && errno != ENOENT) {
    throw std::runtime_error("control socket: cannot remove the stale socket " + path + ": " + std::strerror(errno));
  }
}

struct ControlServer::Client {
  ControlServer* server = nullptr;
  int fd = -1;
  pthread_t thread{};
  bool started = false;
  std::atomic<bool> done{false};

  static void* main(void* self) {
    auto* c = static_cast<Client*>(self);
    c->server->serve_one(*c);
    // The peer sees the end at once; the fd itself is closed when the thread is joined.
    ::shutdown(c->fd, SHUT_RDWR);
    c->done.store(true);
    return nullptr;
  }
  ~Client() {
    if (started) pthread_join(thread, nullptr);
    if (fd >= 0) ::close(fd);
  }
};

ControlServer::ControlServer(ControlServerOptions options, Serve serve, Log log)
    : options_(std::move(options)), serve_(std::move(serve)), log_(std::move(log)) {
  if (options_.max_clients < 1) throw std::invalid_argument("control server: max_clients must be >= 1");
}

ControlServer::~ControlServer() { stop(); }

void ControlServer::bind() {
  const std::string& path = options_.socket_path;
  const sockaddr_un addr = address(path);
  std::error_code ec;
  std::filesystem::create_directories(std::filesystem::path(path).parent_path(), ec);
  if (options_.group_check) {
    const struct group* g = ::getgrnam(options_.group.c_str());
    if (g == nullptr) {
      throw std::runtime_error("control socket: group '" + options_.group +
                               "' does not exist (the package creates it with sysusers; or set control.group)");
    }
    group_id_ = g->gr_gid;
  }
  claim_socket_path(path);
  listen_fd_ = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (listen_fd_ < 0) throw std::runtime_error(std::string("control socket: ") + std::strerror(errno));
  const mode_t old = ::umask(0117);  // 0660: owner and group only
  const int rc = ::bind(listen_fd_, reinterpret_cast<const sockaddr*>(&addr), sizeof addr);
  ::umask(old);
  if (rc != 0) throw std::runtime_error("control socket: cannot bind " + path + ": " + std::strerror(errno));
  struct stat st {};
  if (::lstat(path.c_str(), &st) == 0) {
    socket_dev_ = st.st_dev;
    socket_ino_ = st.st_ino;
    bound_ = true;
  }
  if (options_.group_check) {
    if (::chown(path.c_str(), static_cast<uid_t>(-1), group_id_) != 0) {
      log_("rigdrived: cannot give " + path + " to group " + options_.group + ": " + std::strerror(errno));
    }
  } else {
    ::chmod(path.c_str(), 0666);
  }
  if (::listen(listen_fd_, 16) != 0) throw std::runtime_error(std::string("control socket: listen: ") + std::strerror(errno));
}

void ControlServer::start() {
  if (listen_fd_ < 0) throw std::logic_error("control server: start() before bind()");
  accept_thread_ = std::thread([this] { accept_main(); });
}

void ControlServer::stop() {
  stopping_.store(true);
  if (listen_fd_ >= 0) ::shutdown(listen_fd_, SHUT_RDWR);
  if (accept_thread_.joinable()) accept_thread_.join();
  std::list<std::unique_ptr<Client>> gone;
  {
    std::lock_guard<std::mutex> lock(clients_mutex_);
    // The fds stay open until each thread is joined (~Client), so shutdown() cannot hit a reused fd.
    for (const auto& c : clients_) ::shutdown(c->fd, SHUT_RDWR);
    gone.swap(clients_);
  }
  gone.clear();  // joins
  if (listen_fd_ >= 0) {
    ::close(listen_fd_);
    listen_fd_ = -1;
  }
  release_path();
}

void ControlServer::release_path() {
  if (!bound_) return;
  bound_ = false;
  struct stat st {};
  const std::string& path = options_.socket_path;
  // Only the socket we bound: not one a later daemon put there, not a file someone replaced it by.
  if (::lstat(path.c_str(), &st) == 0 && S_ISSOCK(st.st_mode) && st.st_dev == socket_dev_ && st.st_ino == socket_ino_) {
    ::unlink(path.c_str());
  }
}

std::size_t ControlServer::clients() const {
  std::lock_guard<std::mutex> lock(clients_mutex_);
  std::size_t n = 0;
  for (const auto& c : clients_) n += c->done.load() ? 0 : 1;
  return n;
}

void ControlServer::reap_finished() {
  std::list<std::unique_ptr<Client>> finished;
  {
    std::lock_guard<std::mutex> lock(clients_mutex_);
    for (auto it = clients_.begin(); it != clients_.end();) {
      if ((*it)->done.load()) {
        finished.push_back(std::move(*it));
        it = clients_.erase(it);
      } else {
        ++it;
      }
    }
  }
  finished.clear();  // joins outside the lock
}

void ControlServer::serve_one(Client& c) {
  link::LineChannel ch(c.fd, false);
  ch.set_send_stall_limit(options_.send_stall_limit);
  try {
    const PeerCredentials peer = peer_credentials(c.fd);
    if (options_.group_check && !peer_allowed(peer, group_id_, ::geteuid())) {
      ch.send_line("refused uid " + std::to_string(peer.uid) + " is not in the group '" + options_.group +
                   "' (add the user to it: usermod -aG " + options_.group + " USER)");
      log_("rigdrived: refused a control connection from uid " + std::to_string(peer.uid) + " pid " +
           std::to_string(peer.pid));
      return;
    }
    serve_(ch);
  } catch (const std::exception& e) {
    if (!stopping_.load()) log_(std::string("rigdrived: control connection: ") + e.what());
  }
}

void ControlServer::accept_main() {
  while (!stopping_.load()) {
    pollfd p{listen_fd_, POLLIN, 0};
    const int ready = ::poll(&p, 1, 200);
    reap_finished();
    if (ready <= 0) continue;
    const int fd = ::accept4(listen_fd_, nullptr, nullptr, SOCK_CLOEXEC);
    if (fd < 0) {
      if (errno == EINTR || errno == EAGAIN || errno == ECONNABORTED) continue;
      if (stopping_.load()) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));  // EMFILE and the like: no spinning
      continue;
    }
    if (clients() >= static_cast<std::size_t>(options_.max_clients)) {
      const std::string why = "refused " + std::to_string(options_.max_clients) +
                              " control connections are open, the most this daemon serves at once; close one\n";
      [[maybe_unused]] const ssize_t n = ::send(fd, why.data(), why.size(), MSG_DONTWAIT | MSG_NOSIGNAL);
      ::close(fd);
      continue;
    }
    auto c = std::make_unique<Client>();
    c->server = this;
    c->fd = fd;
    pthread_attr_t attr;
    pthread_attr_init(&attr);
    pthread_attr_setstacksize(&attr, client_stack_bytes);
    const int rc = pthread_create(&c->thread, &attr, &Client::main, c.get());
    pthread_attr_destroy(&attr);
    if (rc != 0) {
      log_(std::string("rigdrived: cannot start a control connection thread: ") + std::strerror(rc));
      continue;  // ~Client closes the fd
    }
    c->started = true;
    std::lock_guard<std::mutex> lock(clients_mutex_);
    clients_.push_back(std::move(c));
  }
}

}  // namespace rigdrive::daemon
