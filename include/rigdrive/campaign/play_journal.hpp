#pragma once
// The journal of a campaign's plays, and resuming by replay.
//
// A play on the rig is the one step of a campaign that cannot be redone for free (minutes of rig
// time, wear on the specimen), and everything else is computed from the plays. So every play is
// kept: the drive and its response as float32 RPC III files in plays/, and a line in journal.tsv
// appended (and synced) only after both files are complete on disk. A crash at any moment leaves
// a journal of complete plays, and at most a stray file that the next run overwrites.
//
// A stopped campaign resumes by running again from the start: its computation is deterministic,
// so it asks the rig for the same drives in the same order, and a play found in the journal is
// answered from it instead of the rig. The first play not in the journal goes to the rig. Drives
// and responses are rounded to float32 on every path (as the files hold them), so a resumed
// campaign computes bit for bit what an uninterrupted one would have.
//
// If a recomputed drive is not the journaled one (the campaign file or the program changed), the
// journal no longer describes this campaign: JournalMismatch says where, and nothing is played.

#include "rigdrive/control/rig.hpp"

#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

namespace rigdrive::campaign {

class JournalMismatch : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct JournalEntry {
  int index = 0;       // 1, 2, ...
  std::string label;   // "noise", "linear-0", ...
  std::string drive_file, response_file;  // relative to the campaign directory
};

// Reads journal.tsv; a torn last line (a crash while appending) is ignored, any other bad line is
// an error naming the file and line.
std::vector<JournalEntry> read_journal(const std::filesystem::path& directory);

class JournaledRig final : public control::Rig {
 public:
  JournaledRig(control::Rig& rig, std::filesystem::path directory);

  // The label of the next play (shown in the journal and the file names).
  void label_next(std::string label) { next_label_ = std::move(label); }
  const std::string& next_label() const { return next_label_; }
  signal::TimeHistory play(const signal::TimeHistory& drive) override;

  Eigen::Index drive_channels() const override { return rig_.drive_channels(); }
  Eigen::Index response_channels() const override { return rig_.response_channels(); }
  double sample_rate() const override { return rig_.sample_rate(); }
  std::string describe() const override { return rig_.describe(); }

  int journaled() const { return static_cast<int>(entries_.size()); }
  int replayed() const { return replayed_; }
  int played() const { return played_; }
  // True while the next play would still be answered from the journal.
  bool replaying() const { return next_ < entries_.size(); }
  // Whether the last play was answered from the journal.
  bool last_replayed() const { return last_replayed_; }

 private:
  control::Rig& rig_;
  std::filesystem::path directory_;
  std::vector<JournalEntry> entries_;
  std::size_t next_ = 0;
  std::string next_label_ = "play";
  int replayed_ = 0;
  int played_ = 0;
  bool last_replayed_ = false;
};

// The history with every sample rounded to float32 (what a float RPC III file holds).
signal::TimeHistory rounded_to_float(const signal::TimeHistory& history);

}  // namespace rigdrive::campaign
