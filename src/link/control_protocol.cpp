#include "rigdrive/link/control_protocol.hpp"

#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <sstream>
#include <stdexcept>

namespace rigdrive::link {

void LineChannel::write_all(const void* data, std::size_t size) {
  const auto* p = static_cast<const char*>(data);
  const bool limited = send_stall_limit_.count() > 0;
  while (size > 0) {
    if (limited) {
      pollfd w{fd_, POLLOUT, 0};
      const int rc = ::poll(&w, 1, static_cast<int>(send_stall_limit_.count()));
      if (rc < 0 && errno == EINTR) continue;
      if (rc == 0) {
        throw SendStalled("control socket: the client read nothing for " + std::to_string(send_stall_limit_.count()) +
                          " ms; giving up on it");
      }
    }
    const ssize_t n = ::send(fd_, p, size, MSG_NOSIGNAL | (limited ? MSG_DONTWAIT : 0));
    if (n < 0) {
      if (errno == EINTR || (limited && (errno == EAGAIN || errno == EWOULDBLOCK))) continue;
      throw std::runtime_error(std::string("control socket: send failed: ") + std::strerror(errno));
    }
    p += n;
    size -= static_cast<std::size_t>(n);
  }
}

LineChannel::~LineChannel() {
  if (owns_ && fd_ >= 0) ::close(fd_);
}

void LineChannel::send_line(const std::string& line) {
  if (line.size() >= max_line_bytes || line.find('\n') != std::string::npos) {
    throw std::invalid_argument("control socket: a line must be one line under 4096 bytes");
  }
  const std::string framed = line + "\n";
  write_all(framed.data(), framed.size());
}

void LineChannel::send_blob(const std::vector<std::uint8_t>& bytes) { write_all(bytes.data(), bytes.size()); }

std::optional<std::string> LineChannel::read_line() {
  for (;;) {
    const auto nl = buffer_.find('\n');
    if (nl != std::string::npos) {
      std::string line = buffer_.substr(0, nl);
      buffer_.erase(0, nl + 1);
      return line;
    }
    if (buffer_.size() >= max_line_bytes) throw std::runtime_error("control socket: line longer than 4096 bytes");
    char chunk[1024];
    const ssize_t n = ::recv(fd_, chunk, sizeof chunk, 0);
    if (n < 0) {
      if (errno == EINTR) continue;
      throw std::runtime_error(std::string("control socket: receive failed: ") + std::strerror(errno));
    }
    if (n == 0) return std::nullopt;
    buffer_.append(chunk, static_cast<std::size_t>(n));
  }
}

std::vector<std::uint8_t> LineChannel::read_blob(std::size_t bytes) {
  if (bytes > max_blob_bytes) throw std::runtime_error("control socket: blob of " + std::to_string(bytes) + " bytes is too large");
  std::vector<std::uint8_t> out;
  const std::size_t from_buffer = std::min(bytes, buffer_.size());
  out.insert(out.end(), buffer_.begin(), buffer_.begin() + static_cast<std::ptrdiff_t>(from_buffer));
  buffer_.erase(0, from_buffer);
  std::size_t have = from_buffer;
  constexpr std::size_t chunk = std::size_t{1} << 16;
  while (have < bytes) {
    // Grown by what arrived (the vector doubles), never sized by the announcement alone.
    out.resize(have + std::min(chunk, bytes - have));
    const ssize_t n = ::recv(fd_, out.data() + have, out.size() - have, 0);
    if (n < 0) {
      if (errno == EINTR) continue;
      throw std::runtime_error(std::string("control socket: receive failed: ") + std::strerror(errno));
    }
    if (n == 0) throw std::runtime_error("control socket: connection closed in the middle of a file");
    have += static_cast<std::size_t>(n);
    out.resize(have);
  }
  return out;
}

std::vector<std::pair<std::string, std::string>> parse_fields(const std::string& line) {
  std::vector<std::pair<std::string, std::string>> out;
  std::istringstream in(line);
  std::string word;
  while (in >> word) {
    const auto eq = word.find('=');
    if (eq == std::string::npos) continue;
    out.emplace_back(word.substr(0, eq), word.substr(eq + 1));
  }
  return out;
}

std::string field_value(const std::string& line, const std::string& key) {
  for (const auto& [k, v] : parse_fields(line)) {
    if (k == key) return v;
  }
  return {};
}

}  // namespace rigdrive::link
