#include "rigdrive/schedule/progress_file.hpp"

#include "rigdrive/io/atomic_file.hpp"
#include "rigdrive/io/file_error.hpp"
#include "rigdrive/schedule/schedule_file.hpp"

#include <charconv>
#include <cstdint>
#include <map>
#include <span>
#include <sstream>

namespace rigdrive::schedule {

void write_progress(const std::string& path, const Progress& p) {
  std::ostringstream out;
  out << "schedule=" << p.schedule << "\nplays=" << p.plays << "\nnext_play=" << p.next_play << "\nsample=" << p.sample
      << "\nsummary=" << p.summary << "\nstate=" << p.state << "\n";
  const std::string text = out.str();
  io::write_file_atomically(path, std::span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>(text.data()), text.size()));
}

Progress read_progress(const std::string& path) {
  std::string text;
  try {
    text = io::read_file_bytes(path);
  } catch (const io::FileError& e) {
    throw ScheduleError(std::string(e.what()) + " (no schedule to resume)");
  }
  std::map<std::string, std::string> kv;
  std::istringstream in(text);
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    const auto eq = line.find('=');
    if (eq == std::string::npos) throw ScheduleError(path + ":" + std::to_string(n) + ": not key=value");
    kv[line.substr(0, eq)] = line.substr(eq + 1);
  }
  const auto need = [&](const char* key) -> const std::string& {
    const auto it = kv.find(key);
    if (it == kv.end()) throw ScheduleError(path + ": no " + key);
    return it->second;
  };
  const auto integer = [&](const char* key) {
    const std::string& v = need(key);
    long long x = 0;
    const auto [end, ec] = std::from_chars(v.data(), v.data() + v.size(), x);
    if (ec != std::errc{} || end != v.data() + v.size() || x < 0) throw ScheduleError(path + ": " + key + " is not a count: " + v);
    return x;
  };
  Progress p;
  p.schedule = need("schedule");
  p.plays = integer("plays");
  p.next_play = integer("next_play");
  p.sample = integer("sample");
  p.summary = need("summary");
  p.state = need("state");
  return p;
}

}  // namespace rigdrive::schedule
