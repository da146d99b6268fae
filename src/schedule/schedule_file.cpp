#include "rigdrive/schedule/schedule_file.hpp"

#include "../config/section.hpp"

#include <filesystem>

namespace rigdrive::schedule {

namespace {

using config::Section;
using config::Zero;

// Loops inside loops deeper than this are a mistake in the file, not a test plan.
constexpr int kMaxDepth = 8;
constexpr long long kMaxRepeats = 1000000000;
constexpr double kMaxLevel = 100.0;
constexpr double kMaxJoinS = 600.0;

std::vector<Entry> read_entries(Section& parent, const std::string& base_dir, int depth);

// An entry is a drive played `repeats` times, or a loop of entries ([[entry.entry]]) passed
// through `repeats` times.
Entry read_entry(Section& s, const std::string& base_dir, int depth) {
  Entry e;
  e.label = s.path();
  const bool drive = s.text("drive", e.drive_text);
  s.integer("repeats", 1, kMaxRepeats, e.repeats);
  s.positive_at_most("level", kMaxLevel, e.level);
  const bool joins = s.positive_at_most("join_s", kMaxJoinS, e.join_s, Zero::allowed);
  const bool loop = s.has("entry");
  if (loop && drive) s.fail("entry", "an entry is a drive or a loop of entries, not both");
  if (loop && joins) s.fail("join_s", "belongs to a drive entry (the loop's first drive joins)");
  e.entries = read_entries(s, base_dir, depth + 1);
  s.refuse_unknown();
  if (!loop && !drive) s.fail("drive", "every entry needs a drive (or [[" + s.name_of("entry") + "]] for a loop)");
  if (loop) {
    if (e.entries.empty()) s.fail("entry", "a loop needs at least one entry");
    return e;
  }
  if (e.drive_text.empty()) s.fail("drive", "must not be empty");
  const std::filesystem::path d(e.drive_text);
  e.drive = (d.is_absolute() ? d : std::filesystem::path(base_dir) / d).lexically_normal().string();
  return e;
}

// The [[entry]] list of the file (depth 1) or of a loop.
std::vector<Entry> read_entries(Section& parent, const std::string& base_dir, int depth) {
  if (depth > kMaxDepth && parent.has("entry")) {
    parent.fail("entry", "loops nest at most " + std::to_string(kMaxDepth) + " deep");
  }
  std::vector<Entry> out;
  parent.tables("entry", [&](Section& s, std::size_t) { out.push_back(read_entry(s, base_dir, depth)); });
  return out;
}

Schedule read(const config::TomlFile& file, const std::string& base_dir) {
  Schedule s;
  s.path = file.origin;
  Section::read(file, [&](Section& root) {
    root.table("schedule", [&](Section& t) {
      t.integer("record_every", 0, kMaxRepeats, s.record_every);
      t.positive("record_budget_mb", s.record_budget_mb);
      t.integer("repeats", 1, kMaxRepeats, s.repeats);
      t.positive("drift_warning", s.drift_warning, Zero::allowed);
      t.positive("drift_stop", s.drift_stop, Zero::allowed);
      t.refuse_unknown();
      if (s.drift_warning > 0.0 && s.drift_stop > 0.0 && s.drift_stop < s.drift_warning) {
        t.fail("drift_stop", "must not be below schedule.drift_warning");
      }
    });
    s.entries = read_entries(root, base_dir, 1);
    root.refuse_unknown();
    if (s.entries.empty()) root.fail("entry", "at least one [[entry]] is needed");
  });
  return s;
}

}  // namespace

Schedule parse_schedule(const std::string& toml_text, const std::string& origin, const std::string& base_dir) {
  return read(config::parse_toml_text(toml_text, origin), base_dir);
}

Schedule load_schedule(const std::string& path) {
  const std::filesystem::path folder = std::filesystem::absolute(path).parent_path();
  return read(config::load_toml_file(path), folder.string());
}

}  // namespace rigdrive::schedule
