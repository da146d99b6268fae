#include "rigdrive/link/control_client.hpp"

#include "rigdrive/link/control_messages.hpp"

#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <optional>
#include <sstream>
#include <stdexcept>

namespace rigdrive::link {

ControlClient::ControlClient(const std::string& socket_path) {
  const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) throw std::runtime_error(std::string("socket: ") + std::strerror(errno));
  channel_ = std::make_unique<LineChannel>(fd);
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  if (socket_path.size() >= sizeof addr.sun_path) throw std::runtime_error("socket path too long: " + socket_path);
  std::strncpy(addr.sun_path, socket_path.c_str(), sizeof(addr.sun_path) - 1);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    const int e = errno;
    std::string hint = e == ENOENT || e == ECONNREFUSED ? " (is rigdrived running? systemctl status rigdrive)"
                       : e == EACCES                    ? " (only members of the daemon's group may command the rig)"
                                                        : "";
    throw std::runtime_error("cannot connect to " + socket_path + ": " + std::strerror(e) + hint);
  }
}

namespace {

// The daemon refuses a peer outside its group on connect, then closes: a request sent meanwhile
// fails (EPIPE), but the refusal is already in our receive buffer and says why. Sends `send`;
// when it fails, returns the refusal if there is one, else rethrows.
template <typename Send>
std::optional<std::string> send_or_refusal(LineChannel& channel, Send send) {
  try {
    send();
    return std::nullopt;
  } catch (const std::runtime_error&) {
    std::optional<std::string> reply;
    try {
      reply = channel.read_line();
    } catch (const std::exception&) {
    }
    if (reply && reply_word(*reply) == ReplyWord::refused) return reply;
    throw;
  }
}

}  // namespace

std::string ControlClient::request(const std::string& line) {
  if (auto refused = send_or_refusal(*channel_, [&] { channel_->send_line(line); })) return *refused;
  auto reply = channel_->read_line();
  if (!reply) throw std::runtime_error("the daemon closed the connection");
  return *reply;
}

ControlClient::PlayResult ControlClient::play(const std::vector<std::uint8_t>& drive_rpc3,
                                              const std::function<void(long long, long long, const std::string&)>& progress) {
  PlayResult result;
  if (auto refused = send_or_refusal(*channel_, [&] {
        channel_->send_line(format_request({Verb::play, drive_rpc3.size(), {}}));
        channel_->send_blob(drive_rpc3);
      })) {
    result.refused = true;
    result.reply = *refused;
    return result;
  }
  for (;;) {
    auto line = channel_->read_line();
    if (!line) throw std::runtime_error("the daemon closed the connection during the playback");
    std::istringstream in(*line);
    std::string word;
    in >> word;
    const ReplyWord w = reply_word(*line);
    if (w == ReplyWord::refused || w == ReplyWord::timeout) {
      // Not played: refused, or the RT loop said nothing in time.
      result.refused = true;
      result.reply = *line;
      return result;
    }
    if (w == ReplyWord::progress) {
      long long i = 0, n = 0;
      std::string state;
      in >> i >> n >> state;
      if (progress) progress(i, n, state);
    } else if (w == ReplyWord::warning) {
      result.warnings.push_back(*line);
    } else if (w == ReplyWord::done) {
      result.reply = *line;
    } else if (w == ReplyWord::file) {
      std::size_t n = 0;
      in >> n;
      result.file = channel_->read_blob(n);
      return result;
    }
  }
}

}  // namespace rigdrive::link
