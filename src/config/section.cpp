#include "section.hpp"

#include <cmath>
#include <cstdio>
#include <sstream>

namespace rigdrive::config {

namespace {

std::string join(const std::set<std::string>& keys) {
  std::string out;
  for (const auto& k : keys) out += (out.empty() ? "" : ", ") + k;
  return out;
}

}  // namespace

std::string Section::name_of(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }

void Section::fail_node(const toml::node* at, const std::string& name, const std::string& what) const {
  std::ostringstream out;
  out << *origin_;
  if (at != nullptr && at->source().begin.line > 0) out << ":" << at->source().begin.line;
  out << ": key '" << name << "': " << what;
  throw ConfigFileError(out.str());
}

void Section::fail(const std::string& key, const std::string& what) const {
  const toml::node* n = table_->get(key);
  fail_node(n != nullptr ? n : at_, name_of(key), what);
}

void Section::fail_at(const std::string& at, const std::string& name, const std::string& what) const {
  const toml::node* n = table_->get(at);
  fail_node(n != nullptr ? n : at_, name_of(name), what);
}

void Section::fail_here(const std::string& what) const { fail_node(at_, path_, what); }

const toml::node* Section::take(const std::string& key) {
  known_.insert(key);
  return table_->get(key);
}

void Section::refuse_unknown() const {
  for (const auto& [k, v] : *table_) {
    const std::string key(k.str());
    if (!known_.count(key)) fail_node(&v, name_of(key), "unknown key (known: " + join(known_) + ")");
  }
}

bool Section::number(const std::string& key, double& out) {
  const toml::node* n = take(key);
  if (n == nullptr) return false;
  if (!(n->is_floating_point() || n->is_integer())) fail(key, "must be a number");
  out = *n->value<double>();
  return true;
}

bool Section::finite(const std::string& key, double& out) {
  double v = out;
  if (!number(key, v)) return false;
  if (!std::isfinite(v)) fail(key, "must be finite");
  out = v;
  return true;
}

bool Section::positive(const std::string& key, double& out, Zero zero) {
  double v = out;
  if (!number(key, v)) return false;
  const bool allow_zero = zero == Zero::allowed;
  if (!(allow_zero ? v >= 0.0 : v > 0.0)) fail(key, allow_zero ? "must be >= 0" : "must be > 0");
  out = v;
  return true;
}

bool Section::positive_finite(const std::string& key, double& out, Zero zero) {
  double v = out;
  if (!positive(key, v, zero)) return false;
  if (!std::isfinite(v)) fail(key, "must be finite");
  out = v;
  return true;
}

bool Section::positive_at_most(const std::string& key, double max, double& out, Zero zero) {
  double v = out;
  if (!positive(key, v, zero)) return false;
  if (v > max) {
    char limit[32];
    std::snprintf(limit, sizeof limit, "%g", max);
    fail(key, std::string("must be at most ") + limit);
  }
  out = v;
  return true;
}

bool Section::read_integer(const std::string& key, long long lo, long long hi, long long& out) {
  const toml::node* n = take(key);
  if (n == nullptr) return false;
  if (!n->is_integer()) fail(key, "must be an integer");
  const long long v = *n->value<long long>();
  if (v < lo || v > hi) fail(key, "must be " + std::to_string(lo) + ".." + std::to_string(hi));
  out = v;
  return true;
}

bool Section::text(const std::string& key, std::string& out) {
  const toml::node* n = take(key);
  if (n == nullptr) return false;
  if (!n->is_string()) fail(key, "must be a string");
  out = *n->value<std::string>();
  return true;
}

bool Section::boolean(const std::string& key, bool& out) {
  const toml::node* n = take(key);
  if (n == nullptr) return false;
  if (!n->is_boolean()) fail(key, "must be true or false");
  out = *n->value<bool>();
  return true;
}

bool Section::texts(const std::string& key, std::vector<std::string>& out) {
  const toml::node* n = take(key);
  if (n == nullptr) return false;
  if (!n->is_array()) fail(key, "must be an array of strings");
  std::vector<std::string> v;
  for (const toml::node& e : *n->as_array()) {
    if (!e.is_string()) fail_node(&e, name_of(key), "must be an array of strings");
    v.push_back(*e.value<std::string>());
  }
  out = std::move(v);
  return true;
}

bool Section::numbers(const std::string& key, std::vector<double>& out) {
  const toml::node* n = take(key);
  if (n == nullptr) return false;
  if (!n->is_array()) fail(key, "must be an array of numbers");
  std::vector<double> v;
  for (const toml::node& e : *n->as_array()) {
    if (!(e.is_floating_point() || e.is_integer())) fail_node(&e, name_of(key), "must be an array of numbers");
    v.push_back(*e.value<double>());
  }
  out = std::move(v);
  return true;
}

bool Section::read_choice(const std::string& key, const std::vector<std::string>& choices, std::string& out) {
  std::string v;
  if (take(key) == nullptr) return false;
  text(key, v);
  for (const auto& c : choices) {
    if (c == v) {
      out = v;
      return true;
    }
  }
  std::string list;
  for (const auto& c : choices) list += (list.empty() ? "\"" : ", \"") + c + "\"";
  fail(key, "must be one of " + list + " (not \"" + v + "\")");
}

bool Section::choice(const std::string& key, const std::vector<std::string>& choices, std::string& out) {
  return read_choice(key, choices, out);
}

std::optional<Section> Section::child(const std::string& key) {
  const toml::node* n = take(key);
  if (n == nullptr) return std::nullopt;
  if (!n->is_table()) fail(key, "must be a table ([" + name_of(key) + "])");
  return Section(*origin_, *n->as_table(), name_of(key), n);
}

std::size_t Section::count_elements(const std::string& key) {
  const toml::node* n = take(key);
  if (n == nullptr) return 0;
  if (!n->is_array_of_tables()) fail(key, "must be an array of tables ([[" + name_of(key) + "]])");
  return n->as_array()->size();
}

Section Section::element(const std::string& key, std::size_t index) const {
  const toml::node& n = *table_->get(key)->as_array()->get(index);
  return Section(*origin_, *n.as_table(), name_of(key) + "[" + std::to_string(index) + "]", &n);
}

std::vector<std::string> Section::keys() {
  std::vector<std::string> out;
  for (const auto& [k, v] : *table_) {
    out.emplace_back(k.str());
    known_.insert(out.back());
  }
  return out;
}

bool Section::has(const std::string& key) const { return table_->contains(key); }

bool Section::holds_text(const std::string& key) const {
  const toml::node* n = table_->get(key);
  return n != nullptr && n->is_string();
}

bool Section::holds_table(const std::string& key) const {
  const toml::node* n = table_->get(key);
  return n != nullptr && n->is_table();
}

std::size_t Section::size() const { return table_->size(); }

void Section::refuse(const std::string& key, const std::string& why) {
  if (take(key) != nullptr) fail(key, why);
}

}  // namespace rigdrive::config
