#pragma once
// Who may command the rig over the control socket: the daemon asks the kernel who the peer of a
// connection is and admits root, its own user and the members of its group. The rule is the
// server's alone; a client only sees the refusal (link/control_client.hpp).

#include <sys/types.h>

#include <vector>

namespace rigdrive::daemon {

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

}  // namespace rigdrive::daemon
