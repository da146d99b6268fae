#include "play_sentence.hpp"

#include "rigdrive/daemon/control_protocol.hpp"

#include <cstdio>
#include <cstdlib>
#include <sstream>

namespace rigdrive::cli {

namespace {

std::string field(const std::vector<std::pair<std::string, std::string>>& f, const std::string& key) {
  for (const auto& [k, v] : f) {
    if (k == key) return v;
  }
  return {};
}

// "heartbeat_lost" -> "a node's heartbeat was lost"
std::string fault_words(const std::string& cause) {
  if (cause == "lost_samples") return "too many samples in a row were lost on the bus";
  if (cause == "heartbeat_lost") return "a node's heartbeat was lost";
  if (cause == "emcy") return "a node reported an emergency (EMCY)";
  if (cause == "bus_down") return "the CAN interface went down";
  if (cause == "bus_off") return "the CAN controller went bus-off";
  if (cause == "feedback_stroke") return "an actuator's measured position left its stroke";
  if (cause == "node_fault_status") return "a node reported FAULT or INTERLOCK";
  if (cause == "following_error") return "an actuator did not follow its command (following error)";
  if (cause == "estop") return "an emergency stop was requested";
  return "a fault (" + cause + ")";
}

}  // namespace

std::string play_sentence(const std::string& done, double rate_hz, long long drive_samples,
                          const std::string& response_path) {
  std::istringstream words(done);
  std::string head, outcome;
  words >> head >> outcome;
  const auto f = daemon::parse_fields(done);
  const long long played = std::atoll(field(f, "samples").c_str());
  const long long lost = std::atoll(field(f, "lost").c_str());
  const long long missing = std::atoll(field(f, "missing").c_str());
  char at[96];
  std::snprintf(at, sizeof at, "%.1f s into the drive (sample %lld of %lld)", rate_hz > 0 ? static_cast<double>(played) / rate_hz : 0.0,
                played, drive_samples);
  std::string s;
  if (outcome == "ok") {
    char len[64];
    std::snprintf(len, sizeof len, "%.1f s", rate_hz > 0 ? static_cast<double>(drive_samples) / rate_hz : 0.0);
    s = "The drive played to its end (" + std::string(len) + ") and the rig ramped back to its hold position";
    s += lost > 0 ? "; " + std::to_string(lost) + " ticks were lost on the bus." : ", with no tick lost.";
  } else if (outcome == "fault") {
    s = "The play stopped in a fault " + std::string(at) + ": " + fault_words(field(f, "last_fault")) +
        ". The rig ramped to its hold position and disabled; " + std::to_string(missing) +
        " samples of the drive were not played, " + std::to_string(lost) + " ticks were lost. Run `rigdrive reset` before the next play.";
  } else if (outcome == "stopped") {
    s = "The play was stopped " + std::string(at) + " and the rig ramped to its hold position; " +
        std::to_string(missing) + " samples of the drive were not played.";
  } else {
    return done;  // a line this client does not know: shown as it is
  }
  if (!response_path.empty()) s += " The response is in " + response_path + ".";
  const std::string recording = field(f, "recording");
  if (!recording.empty()) s += " The daemon's full record is " + recording + ".";
  if (done.find(" recording_error=") != std::string::npos) {
    s += " The daemon could not keep its full record: " + done.substr(done.find(" recording_error=") + 17) + ".";
  }
  return s;
}

}  // namespace rigdrive::cli
