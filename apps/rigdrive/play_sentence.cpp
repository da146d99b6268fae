#include "play_sentence.hpp"

#include "fault_words.hpp"

#include "rigdrive/link/control_protocol.hpp"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <sstream>

namespace rigdrive::cli {

namespace {

// At most this many warnings are spelled out; the rest are counted.
constexpr std::size_t kWarningsSaid = 5;

std::string warnings_words(const std::vector<std::string>& lines, long long total) {
  if (total <= 0) return {};
  std::string s = total == 1 ? " There was 1 response warning: " : " There were " + std::to_string(total) + " response warnings: ";
  for (std::size_t i = 0; i < lines.size() && i < kWarningsSaid; ++i) s += (i > 0 ? "; " : "") + warning_words(lines[i]);
  const long long said = static_cast<long long>(std::min(lines.size(), kWarningsSaid));
  if (total > said) s += "; and " + std::to_string(total - said) + " more (--key-value lists up to 100)";
  return s + ".";
}

}  // namespace

std::string play_sentence(const std::string& done, double rate_hz, long long drive_samples,
                          const std::string& response_path, const std::vector<std::string>& warnings) {
  std::istringstream words(done);
  std::string head, outcome;
  words >> head >> outcome;
  const auto f = link::parse_fields(done);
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
    s = "The play stopped in a fault " + std::string(at) + ": " + fault_words(f, rate_hz) +
        ". The rig ramped to its hold position and disabled; " + std::to_string(missing) +
        " samples of the drive were not played, " + std::to_string(lost) + " ticks were lost. Run `rigdrive reset` before the next play.";
  } else if (outcome == "stopped") {
    s = "The play was stopped " + std::string(at) + " and the rig ramped to its hold position; " +
        std::to_string(missing) + " samples of the drive were not played.";
  } else {
    return done;  // a line this client does not know: shown as it is
  }
  const std::string total = field(f, "warnings");
  s += warnings_words(warnings, total.empty() ? static_cast<long long>(warnings.size()) : std::atoll(total.c_str()));
  if (!response_path.empty()) s += " The response is in " + response_path + ".";
  const std::string recording = field(f, "recording");
  if (!recording.empty()) s += " The daemon's full record is " + recording + ".";
  if (done.find(" recording_error=") != std::string::npos) {
    s += " The daemon could not keep its full record: " + done.substr(done.find(" recording_error=") + 17) + ".";
  }
  return s;
}

}  // namespace rigdrive::cli
