#pragma once
// Private to the library, like toml_file.hpp. One table of a configuration file read strictly:
// each key is named once, where it is read into its member with its check, and the section
// records it; when the section is done, a key it never read is refused ("unknown key (known:
// ...)"), so a typo never silently leaves a default in place. Every error is a ConfigFileError
// "file:line: key 'actuator[1].node': must be 1..32": the section knows its own path.
//
//   config::Section::read(file, [&](config::Section& root) {
//     root.table("playback", [&](config::Section& p) { p.positive("ramp_out_s", c.ramp_out_s); });
//     root.tables("actuator", [&](config::Section& a, std::size_t) { a.text("name", ...); });
//   });
//
// A reader leaves its member untouched when the key is absent (the member's default stays); a
// sub-table's or an element's read runs only when it is there.

#include "toml_file.hpp"

#include <cstddef>
#include <optional>
#include <set>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

namespace rigdrive::config {

// Whether 0 passes a check for a positive number.
enum class Zero { refused, allowed };

// The names a typed choice takes, each with the value it stands for.
template <class Enum>
using Choices = std::vector<std::pair<std::string, Enum>>;

class Section {
 public:
  // Reads the whole file as the root section (path ""), then refuses its unread keys.
  template <class Read>
  static void read(const TomlFile& file, Read&& read_root) {
    Section root(file.origin, file.root, "", nullptr);
    read_root(root);
    root.refuse_unknown();
  }

  const std::string& origin() const { return *origin_; }
  // How messages name the section: "" (the root), "playback", "actuator[1]", "entry[0].entry[2]".
  const std::string& path() const { return path_; }
  // The full name of one of its keys: "playback.ramp_out_s".
  std::string name_of(const std::string& key) const;

  // Typed reads. Each makes `key` known here, leaves `out` untouched when it is absent and says
  // whether it was there.
  bool number(const std::string& key, double& out);
  bool finite(const std::string& key, double& out);  // a number, but not inf or nan
  bool positive(const std::string& key, double& out, Zero zero = Zero::refused);
  bool positive_finite(const std::string& key, double& out, Zero zero = Zero::refused);  // and not inf
  // A positive number of at most `max` (a time that must fit the clocks it becomes, a rate a rig
  // can run at): 1e300 is refused here, naming the key.
  bool positive_at_most(const std::string& key, double max, double& out, Zero zero = Zero::refused);
  template <class Int>
  bool integer(const std::string& key, long long lo, long long hi, Int& out) {
    static_assert(std::is_integral_v<Int>);
    long long v = static_cast<long long>(out);
    if (!read_integer(key, lo, hi, v)) return false;
    out = static_cast<Int>(v);
    return true;
  }
  bool text(const std::string& key, std::string& out);
  bool boolean(const std::string& key, bool& out);
  bool texts(const std::string& key, std::vector<std::string>& out);
  bool numbers(const std::string& key, std::vector<double>& out);
  // One of `choices`, kept as the text.
  bool choice(const std::string& key, const std::vector<std::string>& choices, std::string& out);
  // One of `choices`, as the value its name stands for: {{"realtime", Pacing::realtime}, ...}.
  template <class Enum>
    requires std::is_enum_v<Enum>
  bool choice(const std::string& key, const Choices<std::type_identity_t<Enum>>& choices, Enum& out) {
    std::vector<std::string> names;
    for (const auto& [name, value] : choices) names.push_back(name);
    std::string given;
    if (!read_choice(key, names, given)) return false;
    for (const auto& [name, value] : choices) {
      if (given == name) out = value;
    }
    return true;
  }

  // The sub-table [path.key], read by `read(Section&)` when it is there; whether it was.
  template <class Read>
  bool table(const std::string& key, Read&& read_table) {
    std::optional<Section> s = child(key);
    if (!s) return false;
    read_table(*s);
    s->refuse_unknown();
    return true;
  }
  // The array of tables [[path.key]], each element read by `read(Section&, index)` as
  // "key[index]"; how many there were (0 when absent).
  template <class Read>
  std::size_t tables(const std::string& key, Read&& read_element) {
    const std::size_t n = count_elements(key);
    for (std::size_t i = 0; i < n; ++i) {
      Section s = element(key, i);
      read_element(s, i);
      s.refuse_unknown();
    }
    return n;
  }
  // Every key present (in key order), all made known: a table of free names ([rig.parameters]),
  // read one by one by the caller.
  std::vector<std::string> keys();

  // What the file holds, without making a key known.
  bool has(const std::string& key) const;
  bool holds_text(const std::string& key) const;
  bool holds_table(const std::string& key) const;
  std::size_t size() const;

  // A key that does not belong here in this case ("is for kind = \"fmu\""): known, so the
  // section's list of known keys stays whole, and refused when present.
  void refuse(const std::string& key, const std::string& why);

  // Refuses every key present but not read so far. Done for every section when its read ends; a
  // reader calls it itself after its reads and before the checks between keys, so that a
  // misspelt key is named as unknown rather than as the key it leaves missing.
  void refuse_unknown() const;

  // Fails at the key's line (the section's when the key is absent), naming path.key.
  [[noreturn]] void fail(const std::string& key, const std::string& what) const;
  // Fails at the line of key `at`, naming path.name: a check between keys that is about `name`.
  [[noreturn]] void fail_at(const std::string& at, const std::string& name, const std::string& what) const;
  // Fails naming the section itself ("target: needs file = ...").
  [[noreturn]] void fail_here(const std::string& what) const;

 private:
  Section(const std::string& origin, const toml::table& table, std::string path, const toml::node* at)
      : origin_(&origin), table_(&table), path_(std::move(path)), at_(at) {}

  // The key's node, made known; nullptr when absent.
  const toml::node* take(const std::string& key);
  [[noreturn]] void fail_node(const toml::node* at, const std::string& name, const std::string& what) const;
  bool read_integer(const std::string& key, long long lo, long long hi, long long& out);
  bool read_choice(const std::string& key, const std::vector<std::string>& choices, std::string& out);
  std::optional<Section> child(const std::string& key);
  std::size_t count_elements(const std::string& key);
  Section element(const std::string& key, std::size_t index) const;

  const std::string* origin_;
  const toml::table* table_;
  std::string path_;
  const toml::node* at_;  // the table's own node, for its line; nullptr for the root
  std::set<std::string> known_;
};

}  // namespace rigdrive::config
