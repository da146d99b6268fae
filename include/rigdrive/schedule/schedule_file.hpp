#pragma once
// A durability schedule (SCHEDULE.toml, documented in docs/schedule.md): drives played in blocks,
// each a number of times back to back at a level, blocks nested in loops, the whole repeated.
//
//   [schedule]            repeats (whole cycle), drift_warning, drift_stop, record_every,
//                         record_budget_mb
//   [[entry]]             drive (relative to the schedule file), repeats, level, join_s
//   [[entry]]             or a loop: repeats and its own [[entry.entry]] list (no drive)
//
// Reading is strict like the other configuration files: an unknown key, a wrong type or a value
// out of range is a config::ConfigFileError naming the file, the line and the full key. What goes
// wrong later, with the plan and its drives, is a ScheduleError.

#include "rigdrive/config/config_file_error.hpp"

#include <stdexcept>
#include <string>
#include <vector>

namespace rigdrive::schedule {

// A plan that cannot be made or played: too many plays, a drive that cannot be read, a progress
// file that does not match.
class ScheduleError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct Entry {
  std::string label;        // "entry[1]", "entry[0].entry[2]": how messages name it
  std::string drive;        // the drive's path, resolved against the schedule's folder; "" for a loop
  std::string drive_text;   // as written in the file
  long long repeats = 1;    // back to back (a drive), or passes through `entries` (a loop)
  double level = 1.0;       // scale about each actuator's hold position; a loop's multiplies its entries'
  double join_s = 0.0;      // taper from the previous drive's last sample to this drive's first
  std::vector<Entry> entries;  // a loop's entries
  bool is_loop() const { return drive.empty(); }
};

struct Schedule {
  std::string path;               // the file it was read from
  long long repeats = 1;          // the whole cycle
  double drift_warning = 0.0;     // RMS error ratio against the first pass that warns (0: off)
  double drift_stop = 0.0;        // ... that stops the schedule (0: off)
  long long record_every = 0;     // the full record of every Nth play (0: none)
  double record_budget_mb = 1024; // the full records together; the oldest go first beyond it
  std::vector<Entry> entries;
};

// Throws config::ConfigFileError ("SCHEDULE.toml:7: key 'entry[1].level': must be > 0").
Schedule load_schedule(const std::string& path);
// `base_dir`: the folder relative drive paths are taken from.
Schedule parse_schedule(const std::string& toml_text, const std::string& origin, const std::string& base_dir);

}  // namespace rigdrive::schedule
