#include "rigdrive/link/control_messages.hpp"

#include <array>
#include <charconv>
#include <sstream>

namespace rigdrive::link {

namespace {
constexpr std::array<std::pair<Verb, std::string_view>, 8> verbs{{
    {Verb::status, "status"},
    {Verb::limits, "limits"},
    {Verb::play, "play"},
    {Verb::stop, "stop"},
    {Verb::estop, "estop"},
    {Verb::reset, "reset"},
    {Verb::disarm, "disarm"},
    {Verb::schedule, "schedule"},
}};
constexpr std::array<std::pair<ReplyWord, std::string_view>, 9> reply_words{{
    {ReplyWord::status, "status"},
    {ReplyWord::limits, "limits"},
    {ReplyWord::ok, "ok"},
    {ReplyWord::refused, "refused"},
    {ReplyWord::timeout, "timeout"},
    {ReplyWord::progress, "progress"},
    {ReplyWord::done, "done"},
    {ReplyWord::file, "file"},
    {ReplyWord::warning, "warning"},
}};
}  // namespace

std::string_view to_string(Verb v) noexcept {
  for (const auto& [verb, name] : verbs) {
    if (verb == v) return name;
  }
  return "?";
}

std::optional<Verb> parse_verb(std::string_view word) noexcept {
  for (const auto& [verb, name] : verbs) {
    if (name == word) return verb;
  }
  return std::nullopt;
}

std::string format_request(const ControlRequest& r) {
  std::string line(to_string(r.verb));
  if (r.verb == Verb::play) line += " " + std::to_string(r.drive_bytes);
  if (r.verb == Verb::schedule) line += " " + r.argument;
  return line;
}

std::variant<ControlRequest, std::string> parse_request(const std::string& line) {
  std::istringstream in(line);
  std::string word;
  in >> word;
  const std::optional<Verb> verb = parse_verb(word);
  if (!verb) return "refused unknown command '" + word + "' (status, limits, play, stop, estop, reset, disarm, schedule)";
  ControlRequest r;
  r.verb = *verb;
  if (r.verb == Verb::play) {
    std::string bytes;
    in >> bytes;
    const auto [end, ec] = std::from_chars(bytes.data(), bytes.data() + bytes.size(), r.drive_bytes);
    if (ec != std::errc{} || end != bytes.data() + bytes.size() || r.drive_bytes == 0) {
      return std::string("refused usage: play <bytes>, then the RPC III drive");
    }
  }
  if (r.verb == Verb::schedule) {
    // The rest of the line: a path may hold spaces.
    std::string what;
    in >> what;
    std::string rest;
    std::getline(in, rest);
    rest.erase(0, rest.find_first_not_of(' '));
    if (what == "run" && !rest.empty()) {
      r.argument = "run " + rest;
    } else if ((what == "resume" || what == "stop") && rest.empty()) {
      r.argument = what;
    } else {
      return std::string("refused usage: schedule run <absolute path> | schedule resume | schedule stop");
    }
    return r;
  }
  std::string extra;
  if (in >> extra) return "refused '" + word + "' takes no '" + extra + "'";
  return r;
}

std::string exact_text(double x) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, x);
  return std::string(buf, r.ptr);
}

ReplyWord reply_word(std::string_view line) noexcept {
  const std::string_view word = line.substr(0, line.find(' '));
  for (const auto& [w, name] : reply_words) {
    if (name == word) return w;
  }
  return ReplyWord::unknown;
}

}  // namespace rigdrive::link
