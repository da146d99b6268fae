#include "rigdrive/campaign/play_journal.hpp"

#include "rigdrive/io/rpc3.hpp"
#include "rigdrive/signal/sample_rate.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fcntl.h>
#include <fstream>
#include <sstream>
#include <unistd.h>

namespace rigdrive::campaign {

namespace fs = std::filesystem;

namespace {

constexpr const char* journal_name = "journal.tsv";
constexpr const char* journal_header = "# rigdrive play journal v1: index<TAB>label<TAB>drive file<TAB>response file";

std::vector<std::string> split_tabs(const std::string& line) {
  std::vector<std::string> out;
  std::size_t start = 0;
  for (;;) {
    const std::size_t tab = line.find('\t', start);
    out.push_back(line.substr(start, tab == std::string::npos ? std::string::npos : tab - start));
    if (tab == std::string::npos) break;
    start = tab + 1;
  }
  return out;
}

// Appends one line and syncs it, so the journal names a play only once it is on disk.
void append_synced(const fs::path& path, const std::string& line) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (fd < 0) throw std::runtime_error(path.string() + ": cannot open the journal: " + std::strerror(errno));
  const std::string text = line + "\n";
  const ssize_t n = ::write(fd, text.data(), text.size());
  const bool ok = n == static_cast<ssize_t>(text.size()) && ::fsync(fd) == 0;
  const int err = errno;
  ::close(fd);
  if (!ok) throw std::runtime_error(path.string() + ": cannot append to the journal: " + std::strerror(err));
}

io::Rpc3WriteOptions play_file_options(io::Rpc3TimeType type) {
  io::Rpc3WriteOptions o;
  o.floating_point = true;
  o.time_type = type;
  o.date = "";  // the same play gives the same file
  return o;
}

std::string safe_label(const std::string& label) {
  std::string s;
  for (char c : label) s += (std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_') ? c : '_';
  return s.empty() ? "play" : s;
}

}  // namespace

signal::TimeHistory rounded_to_float(const signal::TimeHistory& history) {
  signal::TimeHistory out = history;
  out.data() = history.data().cast<float>().cast<double>();
  return out;
}

std::vector<JournalEntry> read_journal(const fs::path& directory) {
  std::vector<JournalEntry> entries;
  const fs::path path = directory / journal_name;
  std::ifstream in(path, std::ios::binary);
  if (!in) return entries;
  std::stringstream buffer;
  buffer << in.rdbuf();
  const std::string text = buffer.str();
  std::size_t start = 0;
  int line_no = 0;
  while (start < text.size()) {
    const std::size_t end = text.find('\n', start);
    ++line_no;
    if (end == std::string::npos) break;  // torn last line: the play it named is not complete
    const std::string line = text.substr(start, end - start);
    start = end + 1;
    if (line.empty() || line[0] == '#') continue;
    const auto f = split_tabs(line);
    JournalEntry e;
    char* stop = nullptr;
    e.index = f.size() == 4 ? static_cast<int>(std::strtol(f[0].c_str(), &stop, 10)) : 0;
    if (f.size() != 4 || stop == f[0].c_str() || *stop != '\0' || e.index != static_cast<int>(entries.size()) + 1) {
      throw std::runtime_error(path.string() + ":" + std::to_string(line_no) +
                               ": not a journal line of play " + std::to_string(entries.size() + 1) +
                               " (index, label, drive file, response file separated by tabs)");
    }
    e.label = f[1];
    e.drive_file = f[2];
    e.response_file = f[3];
    entries.push_back(std::move(e));
  }
  return entries;
}

JournaledRig::JournaledRig(control::Rig& rig, fs::path directory)
    : rig_(rig), directory_(std::move(directory)), entries_(read_journal(directory_)) {
  fs::create_directories(directory_ / "plays");
  if (!fs::exists(directory_ / journal_name)) append_synced(directory_ / journal_name, journal_header);
}

signal::TimeHistory JournaledRig::play(const signal::TimeHistory& drive_in) {
  const signal::TimeHistory drive = rounded_to_float(drive_in);
  const std::string label = next_label_;
  next_label_ = "play";
  if (next_ < entries_.size()) {
    const JournalEntry& e = entries_[next_];
    const signal::TimeHistory kept = io::read_rpc3((directory_ / e.drive_file).string()).history;
    std::ostringstream why;
    if (kept.samples() != drive.samples() || kept.channels() != drive.channels()) {
      why << kept.samples() << " x " << kept.channels() << " samples x channels journaled, " << drive.samples() << " x "
          << drive.channels() << " computed";
    } else {
      for (Eigen::Index c = 0; c < drive.channels() && why.str().empty(); ++c) {
        Eigen::Index at = 0;
        const double diff = (kept.channel(c) - drive.channel(c)).cwiseAbs().maxCoeff(&at);
        const double scale = std::max(1e-30, drive.channel(c).cwiseAbs().maxCoeff());
        if (diff > 1e-6 * scale) {
          why << "channel " << drive.info(c).name << " differs by " << diff << " at sample " << at;
        }
      }
    }
    if (e.label != label && why.str().empty()) why << "journaled as '" << e.label << "', this run's play is '" << label << "'";
    if (!why.str().empty()) {
      throw JournalMismatch("play " + std::to_string(e.index) + " of the journal in " + directory_.string() +
                            " is not the drive this campaign computes now (" + why.str() +
                            "): the campaign file or the program changed since it was played. Nothing was played; "
                            "start over with --restart (the old plays are moved aside, not deleted).");
    }
    ++next_;
    ++replayed_;
    last_replayed_ = true;
    signal::TimeHistory response = io::read_rpc3((directory_ / e.response_file).string()).history;
    if (!signal::same_rate(response, drive)) {
      throw JournalMismatch(e.response_file + ": recorded at " +
                            signal::describe_rates(response, drive.sample_rate(), "the drive's rate"));
    }
    // DELTA_T is text in the file: take the rate itself from the drive, as the rig played it.
    return signal::TimeHistory(response.channel_infos(), drive.sample_rate(), response.data());
  }
  signal::TimeHistory response = rounded_to_float(rig_.play(drive));
  JournalEntry e;
  e.index = static_cast<int>(entries_.size()) + 1;
  e.label = label;
  char stem[160];
  std::snprintf(stem, sizeof stem, "plays/%03d-%s", e.index, safe_label(label).c_str());
  e.drive_file = std::string(stem) + ".drv";
  e.response_file = std::string(stem) + ".rsp";
  io::write_rpc3((directory_ / e.drive_file).string(), drive, play_file_options(io::Rpc3TimeType::Drive));
  io::write_rpc3((directory_ / e.response_file).string(), response, play_file_options(io::Rpc3TimeType::Response));
  append_synced(directory_ / journal_name, std::to_string(e.index) + "\t" + e.label + "\t" + e.drive_file + "\t" + e.response_file);
  entries_.push_back(e);
  next_ = entries_.size();
  ++played_;
  last_replayed_ = false;
  return response;
}

}  // namespace rigdrive::campaign
