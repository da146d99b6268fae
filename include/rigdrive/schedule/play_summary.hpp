#pragma once
// One line per play of a schedule, appended to one CSV file as each play ends: which play (its
// ordinal, entry, cycle, repeat), the ticks with an answer missing, and per response channel the
// RMS, the peak (largest magnitude), the drift (the RMS error ratio of this play's response
// against the first play of the same entry, sample by sample) and the pseudo-damage for the
// exponents 3, 5 and 8 (signal/damage.hpp: rainflow, half cycles for the residue; the turning
// points are collected as the play goes, so no play's response is kept for it). A specimen that wears (a bushing
// that softens) shows as a drift that grows over the test.
//
// Each line is written and synced (fdatasync) before the play counts as done: the file is the
// record of which plays were made, and a resume goes on after its last line.

#include <cstddef>
#include <functional>
#include <string>
#include <vector>

namespace rigdrive::schedule {

// Accumulates one play's response, sample by sample.
class PlayStats {
 public:
  // The reference's row (channels values) at a sample, nullptr where it has none: the first play
  // of the same entry (response_file.hpp), read as this play goes.
  using Reference = std::function<const float*(long long sample)>;
  // Receives each row as it is added: the response kept as the next plays' reference.
  using Keep = std::function<void(const float* row)>;
  // Without a reference the drift is 0 (this play is the entry's first).
  explicit PlayStats(int channels, Reference reference = {}, Keep keep = {});
  void add(long long sample, const float* response, bool complete);
  int channels() const { return channels_; }
  long long samples() const { return samples_; }
  long long lost() const { return lost_; }
  double rms(int c) const;
  double peak(int c) const { return peak_[static_cast<std::size_t>(c)]; }
  // RMS error ratio against the reference; 0 without one.
  double drift(int c) const;
  double max_drift() const;
  // Pseudo-damage of channel c for signal::default_damage_exponents() (3, 5, 8).
  std::vector<double> damage(int c) const;

 private:
  int channels_;
  Reference reference_;
  Keep keep_;
  std::vector<double> sum_sq_, peak_, err_sq_, ref_sq_;
  // Turning points as signal::turning_points finds them (gate 0), one sample at a time.
  std::vector<std::vector<double>> turning_;
  std::vector<int> direction_;
  std::vector<double> extreme_, first_;
  long long samples_ = 0;
  long long lost_ = 0;
};

struct PlayRecord {
  long long play = 0;
  long long cycle = 0;
  std::string entry;
  std::string drive;
  double level = 1.0;
  long long repeat = 0;
  long long pass = 0;
  std::string utc;  // when it ended
};

// Creates the file with its header line (play,cycle,entry,...,<channel>_rms,<channel>_peak,
// <channel>_drift, <channel>_damage_b3, _b5, _b8) when it does not exist yet; appends one synced line. Throws io::FileError.
void append_play(const std::string& path, const std::vector<std::string>& channels, const PlayRecord& r,
                 const PlayStats& s);
// The plays listed in the file (their ordinals, in file order); none when it does not exist.
std::vector<long long> plays_in(const std::string& path);

}  // namespace rigdrive::schedule
