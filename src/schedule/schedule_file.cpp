#include "rigdrive/schedule/schedule_file.hpp"

#include "rigdrive/io/atomic_file.hpp"
#include "rigdrive/io/file_error.hpp"

#include "../config/toml_reader.hpp"

#include <filesystem>

namespace rigdrive::schedule {

namespace {

// Loops inside loops deeper than this are a mistake in the file, not a test plan.
constexpr int kMaxDepth = 8;
constexpr long long kMaxRepeats = 1000000000;
constexpr double kMaxLevel = 100.0;
constexpr double kMaxJoinS = 600.0;

std::vector<Entry> parse_entries(const config::TomlReader& r, const toml::node* list, const std::string& prefix,
                                 const std::string& base_dir, int depth) {
  if (!list->is_array_of_tables()) r.fail(list, prefix + "entry", "must be an array of tables ([[" + prefix + "entry]])");
  if (depth > kMaxDepth) r.fail(list, prefix + "entry", "loops nest at most " + std::to_string(kMaxDepth) + " deep");
  std::vector<Entry> out;
  int index = 0;
  for (const toml::node& n : *list->as_array()) {
    const toml::table& t = *n.as_table();
    Entry e;
    e.label = prefix + "entry[" + std::to_string(index++) + "]";
    const std::string p = e.label + ".";
    r.only(t, p, {"drive", "repeats", "level", "join_s", "entry"});
    r.text(t, p, "drive", e.drive_text);
    r.integer(t, p, "repeats", 1, kMaxRepeats, e.repeats);
    r.positive_at_most(t, p, "level", kMaxLevel, e.level);
    r.positive_at_most(t, p, "join_s", kMaxJoinS, e.join_s, true);
    const toml::node* sub = t.get("entry");
    if (sub != nullptr && t.contains("drive")) r.fail(sub, p + "entry", "an entry is a drive or a loop of entries, not both");
    if (sub == nullptr && !t.contains("drive")) r.fail(&t, p + "drive", "every entry needs a drive (or [[" + p + "entry]] for a loop)");
    if (sub == nullptr) {
      if (e.drive_text.empty()) r.fail(t.get("drive"), p + "drive", "must not be empty");
      const std::filesystem::path d(e.drive_text);
      e.drive = (d.is_absolute() ? d : std::filesystem::path(base_dir) / d).lexically_normal().string();
    } else {
      if (t.contains("join_s")) r.fail(t.get("join_s"), p + "join_s", "belongs to a drive entry (the loop's first drive joins)");
      e.entries = parse_entries(r, sub, p, base_dir, depth + 1);
      if (e.entries.empty()) r.fail(sub, p + "entry", "a loop needs at least one entry");
    }
    out.push_back(std::move(e));
  }
  return out;
}

Schedule parse(const std::string& text, const std::string& origin, const std::string& base_dir) {
  const toml::table root = config::parse_toml(text, origin);
  const config::TomlReader r(origin);
  r.only(root, "", {"schedule", "entry"});
  Schedule s;
  s.path = origin;
  if (const toml::table* t = r.table(root, "", "schedule")) {
    r.only(*t, "schedule.", {"repeats", "drift_warning", "drift_stop", "record_every", "record_budget_mb"});
    r.integer(*t, "schedule.", "record_every", 0, kMaxRepeats, s.record_every);
    r.positive(*t, "schedule.", "record_budget_mb", s.record_budget_mb);
    r.integer(*t, "schedule.", "repeats", 1, kMaxRepeats, s.repeats);
    r.positive(*t, "schedule.", "drift_warning", s.drift_warning, true);
    r.positive(*t, "schedule.", "drift_stop", s.drift_stop, true);
    if (s.drift_warning > 0.0 && s.drift_stop > 0.0 && s.drift_stop < s.drift_warning) {
      r.fail(t->get("drift_stop"), "schedule.drift_stop", "must not be below schedule.drift_warning");
    }
  }
  const toml::node* entries = root.get("entry");
  if (entries == nullptr) r.fail(nullptr, "entry", "at least one [[entry]] is needed");
  s.entries = parse_entries(r, entries, "", base_dir, 1);
  if (s.entries.empty()) r.fail(entries, "entry", "at least one [[entry]] is needed");
  return s;
}

}  // namespace

Schedule parse_schedule(const std::string& toml_text, const std::string& origin, const std::string& base_dir) {
  try {
    return parse(toml_text, origin, base_dir);
  } catch (const config::ConfigFileError& e) {
    throw ScheduleError(e.what());
  }
}

Schedule load_schedule(const std::string& path) {
  std::string text;
  try {
    text = io::read_file_bytes(path);
  } catch (const io::FileError& e) {
    throw ScheduleError(e.what());
  }
  const std::filesystem::path folder = std::filesystem::absolute(path).parent_path();
  return parse_schedule(text, path, folder.string());
}

}  // namespace rigdrive::schedule
