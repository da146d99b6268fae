#include "rigdrive/daemon/peer_access.hpp"

#include <sys/socket.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

namespace rigdrive::daemon {

PeerCredentials peer_credentials(int fd) {
  ucred cred{};
  socklen_t len = sizeof cred;
  if (getsockopt(fd, SOL_SOCKET, SO_PEERCRED, &cred, &len) != 0) {
    throw std::runtime_error(std::string("control socket: SO_PEERCRED failed: ") + std::strerror(errno));
  }
  PeerCredentials p;
  p.pid = cred.pid;
  p.uid = cred.uid;
  p.gid = cred.gid;
  // The kernel gives uid, gid and pid; supplementary groups come from /proc. A peer that exits
  // in between simply has none (and is judged by uid and primary gid alone).
  std::ifstream status("/proc/" + std::to_string(cred.pid) + "/status");
  std::string line;
  while (std::getline(status, line)) {
    if (line.rfind("Groups:", 0) == 0) {
      std::istringstream in(line.substr(7));
      long g = 0;
      while (in >> g) p.groups.push_back(static_cast<gid_t>(g));
    }
  }
  return p;
}

bool peer_allowed(const PeerCredentials& peer, gid_t group, uid_t daemon_uid) {
  if (peer.uid == 0 || peer.uid == daemon_uid) return true;
  if (peer.gid == group) return true;
  return std::find(peer.groups.begin(), peer.groups.end(), group) != peer.groups.end();
}

}  // namespace rigdrive::daemon
