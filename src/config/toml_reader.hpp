#pragma once
// Private to the library (toml++ is linked privately, so its headers stay out of the public API).
// Strict reading of a TOML configuration: every problem is an error that names the file, the
// line and the full key ("campaign.toml:12: key 'iteration.tau': must be > 0"), and an unknown
// key is an error too, so a typo never silently leaves a default in place.

#include <toml++/toml.h>

#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace rigdrive::config {

class ConfigFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class TomlReader {
 public:
  explicit TomlReader(std::string origin) : origin_(std::move(origin)) {}
  const std::string& origin() const { return origin_; }

  [[noreturn]] void fail(const toml::node* at, const std::string& key, const std::string& what) const;
  // Rejects keys of `t` not in `known`.
  void only(const toml::table& t, const std::string& prefix, const std::set<std::string>& known) const;
  // Each reader leaves `out` untouched when the key is absent.
  void number(const toml::table& t, const std::string& prefix, const std::string& key, double& out) const;
  void positive(const toml::table& t, const std::string& prefix, const std::string& key, double& out,
                bool allow_zero = false) const;
  // A positive number of at most `max` (a time in seconds that must fit the clocks it becomes,
  // a rate a rig can run at): 1e300 is refused here, naming file, line and key.
  void positive_at_most(const toml::table& t, const std::string& prefix, const std::string& key, double max,
                        double& out, bool allow_zero = false) const;
  void integer(const toml::table& t, const std::string& prefix, const std::string& key, long long lo, long long hi,
               long long& out) const;
  void integer(const toml::table& t, const std::string& prefix, const std::string& key, int lo, int hi, int& out) const;
  void text(const toml::table& t, const std::string& prefix, const std::string& key, std::string& out) const;
  void boolean(const toml::table& t, const std::string& prefix, const std::string& key, bool& out) const;
  void texts(const toml::table& t, const std::string& prefix, const std::string& key, std::vector<std::string>& out) const;
  void numbers(const toml::table& t, const std::string& prefix, const std::string& key, std::vector<double>& out) const;
  // One of `choices`.
  void choice(const toml::table& t, const std::string& prefix, const std::string& key,
              const std::vector<std::string>& choices, std::string& out) const;
  // The sub-table root[key], or nullptr when absent.
  const toml::table* table(const toml::table& root, const std::string& prefix, const std::string& key) const;

 private:
  std::string origin_;
};

// Parses TOML text; a syntax error becomes a ConfigFileError "origin:line: what".
toml::table parse_toml(const std::string& text, const std::string& origin);
// Reads and parses a file; a missing file is a ConfigFileError naming it.
toml::table load_toml(const std::string& path);

}  // namespace rigdrive::config
