#include "toml_reader.hpp"

#include "rigdrive/io/atomic_file.hpp"

#include <cstdio>
#include <fstream>
#include <sstream>

namespace rigdrive::config {

namespace {

std::string join(const std::set<std::string>& s) {
  std::string out;
  for (const auto& k : s) out += (out.empty() ? "" : ", ") + k;
  return out;
}

}  // namespace

void TomlReader::fail(const toml::node* at, const std::string& key, const std::string& what) const {
  std::ostringstream out;
  out << origin_;
  if (at != nullptr && at->source().begin.line > 0) out << ":" << at->source().begin.line;
  out << ": key '" << key << "': " << what;
  throw ConfigFileError(out.str());
}

void TomlReader::only(const toml::table& t, const std::string& prefix, const std::set<std::string>& known) const {
  for (const auto& [k, v] : t) {
    const std::string key(k.str());
    if (!known.count(key)) fail(&v, prefix + key, "unknown key (known: " + join(known) + ")");
  }
}

void TomlReader::number(const toml::table& t, const std::string& prefix, const std::string& key, double& out) const {
  const toml::node* n = t.get(key);
  if (n == nullptr) return;
  if (auto v = n->value<double>(); v && (n->is_floating_point() || n->is_integer())) {
    out = *v;
    return;
  }
  fail(n, prefix + key, "must be a number");
}

void TomlReader::positive(const toml::table& t, const std::string& prefix, const std::string& key, double& out,
                          bool allow_zero) const {
  double v = out;
  number(t, prefix, key, v);
  if (t.get(key) != nullptr && !(allow_zero ? v >= 0.0 : v > 0.0)) {
    fail(t.get(key), prefix + key, allow_zero ? "must be >= 0" : "must be > 0");
  }
  out = v;
}

void TomlReader::positive_at_most(const toml::table& t, const std::string& prefix, const std::string& key, double max,
                                  double& out, bool allow_zero) const {
  double v = out;
  positive(t, prefix, key, v, allow_zero);
  if (t.get(key) != nullptr && v > max) {
    char limit[32];
    std::snprintf(limit, sizeof limit, "%g", max);
    fail(t.get(key), prefix + key, std::string("must be at most ") + limit);
  }
  out = v;
}

void TomlReader::integer(const toml::table& t, const std::string& prefix, const std::string& key, long long lo,
                         long long hi, long long& out) const {
  const toml::node* n = t.get(key);
  if (n == nullptr) return;
  if (!n->is_integer()) fail(n, prefix + key, "must be an integer");
  const long long v = *n->value<long long>();
  if (v < lo || v > hi) fail(n, prefix + key, "must be " + std::to_string(lo) + ".." + std::to_string(hi));
  out = v;
}

void TomlReader::integer(const toml::table& t, const std::string& prefix, const std::string& key, int lo, int hi,
                         int& out) const {
  long long v = out;
  integer(t, prefix, key, static_cast<long long>(lo), static_cast<long long>(hi), v);
  out = static_cast<int>(v);
}

void TomlReader::text(const toml::table& t, const std::string& prefix, const std::string& key, std::string& out) const {
  const toml::node* n = t.get(key);
  if (n == nullptr) return;
  if (!n->is_string()) fail(n, prefix + key, "must be a string");
  out = *n->value<std::string>();
}

void TomlReader::boolean(const toml::table& t, const std::string& prefix, const std::string& key, bool& out) const {
  const toml::node* n = t.get(key);
  if (n == nullptr) return;
  if (!n->is_boolean()) fail(n, prefix + key, "must be true or false");
  out = *n->value<bool>();
}

void TomlReader::texts(const toml::table& t, const std::string& prefix, const std::string& key,
                       std::vector<std::string>& out) const {
  const toml::node* n = t.get(key);
  if (n == nullptr) return;
  if (!n->is_array()) fail(n, prefix + key, "must be an array of strings");
  std::vector<std::string> v;
  for (const toml::node& e : *n->as_array()) {
    if (!e.is_string()) fail(&e, prefix + key, "must be an array of strings");
    v.push_back(*e.value<std::string>());
  }
  out = std::move(v);
}

void TomlReader::numbers(const toml::table& t, const std::string& prefix, const std::string& key,
                         std::vector<double>& out) const {
  const toml::node* n = t.get(key);
  if (n == nullptr) return;
  if (!n->is_array()) fail(n, prefix + key, "must be an array of numbers");
  std::vector<double> v;
  for (const toml::node& e : *n->as_array()) {
    if (!(e.is_floating_point() || e.is_integer())) fail(&e, prefix + key, "must be an array of numbers");
    v.push_back(*e.value<double>());
  }
  out = std::move(v);
}

void TomlReader::choice(const toml::table& t, const std::string& prefix, const std::string& key,
                        const std::vector<std::string>& choices, std::string& out) const {
  std::string v = out;
  text(t, prefix, key, v);
  for (const auto& c : choices) {
    if (c == v) {
      out = v;
      return;
    }
  }
  std::string list;
  for (const auto& c : choices) list += (list.empty() ? "\"" : ", \"") + c + "\"";
  fail(t.get(key), prefix + key, "must be one of " + list + " (not \"" + v + "\")");
}

const toml::table* TomlReader::table(const toml::table& root, const std::string& prefix, const std::string& key) const {
  const toml::node* n = root.get(key);
  if (n == nullptr) return nullptr;
  if (!n->is_table()) fail(n, prefix + key, "must be a table ([" + prefix + key + "])");
  return n->as_table();
}

toml::table parse_toml(const std::string& text, const std::string& origin) {
  try {
    return toml::parse(text, origin);
  } catch (const toml::parse_error& e) {
    std::ostringstream out;
    out << origin << ":" << e.source().begin.line << ": " << e.description();
    throw ConfigFileError(out.str());
  }
}

toml::table load_toml(const std::string& path) {
  io::require_regular_file(path);
  std::ifstream in(path);
  if (!in) throw ConfigFileError(path + ": cannot open the file");
  std::stringstream buffer;
  buffer << in.rdbuf();
  return parse_toml(buffer.str(), path);
}

}  // namespace rigdrive::config
