#include "rigdrive/sim/sim_config.hpp"

#include <toml++/toml.h>

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>

namespace rigdrive::sim {
namespace {

// Reads keys from a TOML table and remembers which were read, so the rest can be reported as
// unknown.
class Reader {
 public:
  Reader(const toml::table& root, std::string origin) : root_(root), origin_(std::move(origin)) {}

  const toml::table* table(const std::string& name) {
    used_.insert(name);
    const toml::node* n = root_.get(name);
    if (n == nullptr) return nullptr;
    if (!n->is_table()) fail(name, "must be a table [" + name + "]");
    return n->as_table();
  }

  void number(const toml::table* t, const std::string& table_name, const std::string& key, double& out) {
    if (t == nullptr) return;
    used_.insert(table_name + "." + key);
    const toml::node* n = t->get(key);
    if (n == nullptr) return;
    if (auto v = n->value<double>()) {
      if (!std::isfinite(*v)) fail(table_name + "." + key, "must be finite");
      out = *v;
      return;
    }
    fail(table_name + "." + key, "must be a number");
  }

  void top_number(const std::string& key, double& out) { number(&root_, "", key, out); }

  void top_int(const std::string& key, int& out) {
    used_.insert("." + key);
    const toml::node* n = root_.get(key);
    if (n == nullptr) return;
    if (auto v = n->value<std::int64_t>(); v && n->is_integer()) {
      out = static_cast<int>(*v);
      return;
    }
    fail(key, "must be an integer");
  }

  void top_bool(const std::string& key, bool& out) {
    used_.insert("." + key);
    const toml::node* n = root_.get(key);
    if (n == nullptr) return;
    if (auto v = n->value<bool>()) {
      out = *v;
      return;
    }
    fail(key, "must be true or false");
  }

  void top_string(const std::string& key, std::string& out) {
    used_.insert("." + key);
    const toml::node* n = root_.get(key);
    if (n == nullptr) return;
    if (auto v = n->value<std::string>()) {
      out = *v;
      return;
    }
    fail(key, "must be a string");
  }

  void duration_ms(const toml::table* t, const std::string& table_name, const std::string& key,
                   std::chrono::nanoseconds& out) {
    double ms = static_cast<double>(out.count()) / 1e6;
    number(t, table_name, key, ms);
    if (ms < 0) fail(table_name + "." + key, "must not be negative");
    out = std::chrono::nanoseconds(static_cast<std::int64_t>(std::llround(ms * 1e6)));
  }

  // Keys of tables read here that nobody asked for.
  void reject_unknown(const std::set<std::string>& array_tables) {
    for (const auto& [k, node] : root_) {
      const std::string key(k.str());
      if (array_tables.count(key) != 0) continue;
      if (node.is_table()) {
        if (used_.count(key) == 0) fail(key, "is not a known table");
        for (const auto& [k2, n2] : *node.as_table()) {
          (void)n2;
          const std::string sub = key + "." + std::string(k2.str());
          if (used_.count(sub) == 0) fail(sub, "is not a known key");
        }
      } else if (used_.count("." + key) == 0) {
        fail(key, "is not a known key");
      }
    }
  }

  [[noreturn]] void fail(const std::string& key, const std::string& what) const {
    throw std::runtime_error(origin_ + ": '" + key + "' " + what);
  }

  const std::string& origin() const { return origin_; }

 private:
  const toml::table& root_;
  std::string origin_;
  std::set<std::string> used_;
};

void read_components(Reader& r, ServoParams& servo, TireParams& tire, SuspensionParams& susp) {
  const toml::table* s = r.table("servo");
  r.number(s, "servo", "bandwidth_hz", servo.bandwidth_hz);
  r.number(s, "servo", "max_velocity", servo.max_velocity);
  r.number(s, "servo", "stroke_limit", servo.stroke_limit);
  const toml::table* t = r.table("tire");
  r.number(t, "tire", "stiffness", tire.stiffness);
  r.number(t, "tire", "damping", tire.damping);
  const toml::table* u = r.table("suspension");
  r.number(u, "suspension", "stiffness", susp.stiffness);
  r.number(u, "suspension", "damping_compression", susp.damping_compression);
  r.number(u, "suspension", "damping_rebound", susp.damping_rebound);
  r.number(u, "suspension", "bump_clearance", susp.bump_clearance);
  r.number(u, "suspension", "rebound_clearance", susp.rebound_clearance);
  r.number(u, "suspension", "stop_linear", susp.stop_linear);
  r.number(u, "suspension", "stop_cubic", susp.stop_cubic);
}

}  // namespace

SimConfig parse_sim_config(const std::string& text, const std::string& origin) {
  toml::table root;
  try {
    root = toml::parse(text, origin);
  } catch (const toml::parse_error& e) {
    std::ostringstream msg;
    msg << origin << ":" << e.source().begin.line << ":" << e.source().begin.column << ": " << e.description();
    throw std::runtime_error(msg.str());
  }
  Reader r(root, origin);
  SimConfig c;
  r.top_string("plant", c.plant);
  if (c.plant != "trailer" && c.plant != "corners") {
    r.fail("plant", "must be \"trailer\" or \"corners\", is \"" + c.plant + "\"");
  }
  // Shared keys go to both parameter sets so --plant can switch without a second file.
  for (double* rate : {&c.trailer.sample_rate_hz, &c.corners.sample_rate_hz}) r.top_number("sample_rate_hz", *rate);
  for (int* sub : {&c.trailer.substeps, &c.corners.substeps}) r.top_int("substeps", *sub);
  for (bool* lin : {&c.trailer.linear, &c.corners.linear}) r.top_bool("linear", *lin);
  for (double* g : {&c.trailer.gravity, &c.corners.gravity}) r.top_number("gravity", *g);

  const toml::table* body = r.table("body");
  if (c.plant == "trailer") {
    r.number(body, "body", "mass", c.trailer.body_mass);
    r.number(body, "body", "roll_inertia", c.trailer.body_roll_inertia);
    const toml::table* axle = r.table("axle");
    r.number(axle, "axle", "mass", c.trailer.axle_mass);
    r.number(axle, "axle", "roll_inertia", c.trailer.axle_roll_inertia);
    r.number(axle, "axle", "track", c.trailer.track);
    r.number(axle, "axle", "spring_track", c.trailer.spring_track);
    read_components(r, c.trailer.servo, c.trailer.tire, c.trailer.suspension);
  } else {
    r.number(body, "body", "mass", c.corners.body_mass);
    r.number(body, "body", "roll_inertia", c.corners.body_roll_inertia);
    r.number(body, "body", "pitch_inertia", c.corners.body_pitch_inertia);
    read_components(r, c.corners.servo, c.corners.tire, c.corners.suspension);
    if (const toml::node* list = root.get("corner")) {
      const toml::array* arr = list->as_array();
      if (arr == nullptr || !arr->is_array_of_tables()) r.fail("corner", "must be an array of tables [[corner]]");
      c.corners.corners.clear();
      int i = 0;
      for (const toml::node& n : *arr) {
        const toml::table& t = *n.as_table();
        const std::string where = "corner[" + std::to_string(i++) + "]";
        Corner corner;
        for (const auto& [k, v] : t) {
          const std::string key(k.str());
          if (key == "name") {
            if (auto s = v.value<std::string>()) corner.name = *s;
            else r.fail(where + ".name", "must be a string");
          } else if (key == "x" || key == "y" || key == "unsprung_mass") {
            auto d = v.value<double>();
            if (!d) r.fail(where + "." + key, "must be a number");
            (key == "x" ? corner.x : key == "y" ? corner.y : corner.unsprung_mass) = *d;
          } else {
            r.fail(where + "." + key, "is not a known key (name, x, y, unsprung_mass)");
          }
        }
        c.corners.corners.push_back(corner);
      }
    }
  }
  const toml::table* nodes = r.table("nodes");
  r.number(nodes, "nodes", "scale_m", c.nodes.scale_m);
  r.duration_ms(nodes, "nodes", "heartbeat_period_ms", c.nodes.heartbeat_period);
  r.duration_ms(nodes, "nodes", "host_heartbeat_timeout_ms", c.nodes.host_heartbeat_timeout);
  r.duration_ms(nodes, "nodes", "hold_ramp_ms", c.nodes.hold_ramp);
  r.number(nodes, "nodes", "hold_position_m", c.nodes.hold_position_m);
  if (!(c.nodes.scale_m > 0)) r.fail("nodes.scale_m", "must be positive");
  if (c.nodes.heartbeat_period.count() <= 0) r.fail("nodes.heartbeat_period_ms", "must be positive");
  r.reject_unknown({"corner"});
  if (c.plant != "corners" && root.get("corner") != nullptr) {
    r.fail("corner", "belongs to plant = \"corners\"");
  }
  // Parameter checks with the file's name in front.
  try {
    if (c.plant == "trailer") validate(c.trailer);
    else validate(c.corners);
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(origin + ": " + e.what());
  }
  return c;
}

SimConfig load_sim_config(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open simulator configuration '" + path + "'");
  std::ostringstream text;
  text << in.rdbuf();
  return parse_sim_config(text.str(), path);
}

std::unique_ptr<Plant> make_plant(const SimConfig& config, const std::string& plant_override) {
  const std::string kind = plant_override.empty() ? config.plant : plant_override;
  if (kind == "trailer") return std::make_unique<TrailerAxle>(config.trailer);
  if (kind == "corners") return std::make_unique<CornersVehicle>(config.corners);
  throw std::invalid_argument("unknown plant '" + kind + "' (trailer or corners)");
}

}  // namespace rigdrive::sim
