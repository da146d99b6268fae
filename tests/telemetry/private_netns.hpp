#pragma once
// Runs a function in a forked child inside a private network namespace whose loopback interface is
// up with multicast on and a route for 224.0.0.0/4, so LCM's UDP multicast works and nothing
// leaves the machine. As root: unshare(CLONE_NEWNET). Otherwise: a user namespace mapping us to
// root first (what `unshare -rn` does). The interface and route are set with ioctl, as
// `ip link set lo up multicast on` and `ip route add 224.0.0.0/4 dev lo` would.
//
// Returns "" on success, else why the namespace could not be made or what the child reported:
// the caller FAILS the test with it (never a silent skip).

#include <arpa/inet.h>
#include <fcntl.h>
#include <net/if.h>
#include <net/route.h>
#include <netinet/in.h>
#include <sched.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <functional>
#include <string>

namespace rigdrive::test {

namespace detail {
inline bool write_file(const char* path, const std::string& text) {
  const int fd = ::open(path, O_WRONLY);
  if (fd < 0) return false;
  const bool ok = ::write(fd, text.data(), text.size()) == static_cast<ssize_t>(text.size());
  ::close(fd);
  return ok;
}

inline std::string enter_namespace() {
  const uid_t uid = ::geteuid();
  const gid_t gid = ::getegid();
  if (uid == 0) {
    if (::unshare(CLONE_NEWNET) != 0) return std::string("unshare(CLONE_NEWNET) as root: ") + std::strerror(errno);
  } else {
    if (::unshare(CLONE_NEWUSER | CLONE_NEWNET) != 0) {
      return std::string("unshare(CLONE_NEWUSER | CLONE_NEWNET): ") + std::strerror(errno) +
             " (unprivileged user namespaces disabled? run as root or set kernel.unprivileged_userns_clone=1)";
    }
    write_file("/proc/self/setgroups", "deny");
    if (!write_file("/proc/self/uid_map", "0 " + std::to_string(uid) + " 1\n") ||
        !write_file("/proc/self/gid_map", "0 " + std::to_string(gid) + " 1\n")) {
      return "cannot write the user namespace's uid_map/gid_map";
    }
  }
  const int s = ::socket(AF_INET, SOCK_DGRAM, 0);
  if (s < 0) return std::string("socket: ") + std::strerror(errno);
  ifreq ifr{};
  std::strncpy(ifr.ifr_name, "lo", IFNAMSIZ - 1);
  if (::ioctl(s, SIOCGIFFLAGS, &ifr) != 0) return std::string("SIOCGIFFLAGS lo: ") + std::strerror(errno);
  ifr.ifr_flags = static_cast<short>(ifr.ifr_flags | IFF_UP | IFF_MULTICAST);
  if (::ioctl(s, SIOCSIFFLAGS, &ifr) != 0) return std::string("ip link set lo up multicast on: ") + std::strerror(errno);
  rtentry route{};
  auto* dst = reinterpret_cast<sockaddr_in*>(&route.rt_dst);
  dst->sin_family = AF_INET;
  dst->sin_addr.s_addr = htonl(0xE0000000U);  // 224.0.0.0
  auto* mask = reinterpret_cast<sockaddr_in*>(&route.rt_genmask);
  mask->sin_family = AF_INET;
  mask->sin_addr.s_addr = htonl(0xF0000000U);  // /4
  auto* gw = reinterpret_cast<sockaddr_in*>(&route.rt_gateway);
  gw->sin_family = AF_INET;
  char dev[] = "lo";
  route.rt_dev = dev;
  route.rt_flags = RTF_UP;
  if (::ioctl(s, SIOCADDRT, &route) != 0) return std::string("ip route add 224.0.0.0/4 dev lo: ") + std::strerror(errno);
  ::close(s);
  return "";
}
}  // namespace detail

// `body` runs in the child and returns "" for success or a failure description.
inline std::string run_in_private_netns(const std::function<std::string()>& body) {
  int pipe_fd[2];
  if (::pipe(pipe_fd) != 0) return "pipe failed";
  const pid_t pid = ::fork();
  if (pid < 0) return "fork failed";
  if (pid == 0) {
    ::close(pipe_fd[0]);
    std::string result = detail::enter_namespace();
    if (result.empty()) {
      try {
        result = body();
      } catch (const std::exception& e) {
        result = std::string("exception: ") + e.what();
      }
    } else {
      result = "cannot make the private network namespace: " + result;
    }
    if (!result.empty()) (void)!::write(pipe_fd[1], result.data(), result.size());
    ::close(pipe_fd[1]);
    ::_exit(result.empty() ? 0 : 1);
  }
  ::close(pipe_fd[1]);
  std::string message;
  char buf[512];
  ssize_t n;
  while ((n = ::read(pipe_fd[0], buf, sizeof buf)) > 0) message.append(buf, static_cast<std::size_t>(n));
  ::close(pipe_fd[0]);
  int status = 0;
  ::waitpid(pid, &status, 0);
  if (WIFEXITED(status) && WEXITSTATUS(status) == 0 && message.empty()) return "";
  return message.empty() ? "child failed without a message (status " + std::to_string(status) + ")" : message;
}

}  // namespace rigdrive::test
