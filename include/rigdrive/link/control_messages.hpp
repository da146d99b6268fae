#pragma once
// The control socket's messages, typed, for the server (daemon) and the client (CLI, campaign's
// DaemonRig) alike: the verbs and reply words are spelled here once (control_protocol.hpp shows
// the exchange).
//
// Replies begin with one word:
//   status    the status line (key=value ...)
//   limits    the rig's rate and every actuator's limits (limits_reply.hpp)
//   ok        the RT loop did it: "ok <verb> state=<STATE>"
//   refused   not done, and why: the RT loop's state table, a bad drive, a limit, busy
//   timeout   the RT loop gave no answer within the deadline; the request may still be carried
//             out when the loop resumes. Never taken for done.
//   progress, warning, done, file   a playback's progress, its response warnings (sent just
//             before done), its end and its recording

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <variant>

namespace rigdrive::link {

enum class Verb : std::uint8_t { status, limits, play, stop, estop, reset, disarm, schedule };
std::string_view to_string(Verb v) noexcept;
std::optional<Verb> parse_verb(std::string_view word) noexcept;

struct ControlRequest {
  Verb verb = Verb::status;
  std::size_t drive_bytes = 0;  // play only: the RPC III bytes that follow the line
  // schedule only: "run <absolute path>", "resume", "stop" (daemon/schedule_job.hpp)
  std::string argument;
};
// "play 1234", "stop", ... The line that asks for it.
std::string format_request(const ControlRequest& r);
// The request a line asks for, or the refusal to send back ("refused usage: ...").
std::variant<ControlRequest, std::string> parse_request(const std::string& line);

// The shortest text that reads back as exactly `x`: a client takes the rig's rate from the status
// line and must not get 204.9 for 204.85.
std::string exact_text(double x);

enum class ReplyWord : std::uint8_t { status, limits, ok, refused, timeout, progress, done, file, warning, unknown };
ReplyWord reply_word(std::string_view line) noexcept;

}  // namespace rigdrive::link
