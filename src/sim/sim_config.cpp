#include "rigdrive/sim/sim_config.hpp"

#include "rigdrive/io/atomic_file.hpp"
#include "../config/toml_reader.hpp"

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>

namespace rigdrive::sim {
namespace {

// The same strict reading as the daemon's and the campaign's files (config/toml_reader.hpp):
// every message names the file, the line and the full key, and unknown keys are errors.
class SimReader {
 public:
  explicit SimReader(const std::string& origin) : r_(origin) {}
  const config::TomlReader& base() const { return r_; }

  // A finite number (TOML allows inf and nan, a plant parameter does not).
  void number(const toml::table* t, const std::string& prefix, const std::string& key, double& out) const {
    if (t == nullptr) return;
    r_.number(*t, prefix, key, out);
    if (t->get(key) != nullptr && !std::isfinite(out)) r_.fail(t->get(key), prefix + key, "must be finite");
  }

  void duration_ms(const toml::table* t, const std::string& prefix, const std::string& key,
                   std::chrono::nanoseconds& out) const {
    if (t == nullptr) return;
    double ms = static_cast<double>(out.count()) / 1e6;
    number(t, prefix, key, ms);
    if (ms < 0) r_.fail(t->get(key), prefix + key, "must not be negative");
    out = std::chrono::nanoseconds(static_cast<std::int64_t>(std::llround(ms * 1e6)));
  }

  // [name] with only the keys listed, or nullptr when absent.
  const toml::table* table(const toml::table& root, const std::string& name, const std::set<std::string>& keys) const {
    const toml::table* t = r_.table(root, "", name);
    if (t != nullptr) r_.only(*t, name + ".", keys);
    return t;
  }

 private:
  config::TomlReader r_;
};

void read_components(const SimReader& r, const toml::table& root, ServoParams& servo, TireParams& tire,
                     SuspensionParams& susp) {
  const toml::table* s = r.table(root, "servo", {"bandwidth_hz", "max_velocity", "stroke_limit"});
  r.number(s, "servo.", "bandwidth_hz", servo.bandwidth_hz);
  r.number(s, "servo.", "max_velocity", servo.max_velocity);
  r.number(s, "servo.", "stroke_limit", servo.stroke_limit);
  const toml::table* t = r.table(root, "tire", {"stiffness", "damping"});
  r.number(t, "tire.", "stiffness", tire.stiffness);
  r.number(t, "tire.", "damping", tire.damping);
  const toml::table* u = r.table(root, "suspension",
                                 {"stiffness", "damping_compression", "damping_rebound", "bump_clearance",
                                  "rebound_clearance", "stop_linear", "stop_cubic"});
  r.number(u, "suspension.", "stiffness", susp.stiffness);
  r.number(u, "suspension.", "damping_compression", susp.damping_compression);
  r.number(u, "suspension.", "damping_rebound", susp.damping_rebound);
  r.number(u, "suspension.", "bump_clearance", susp.bump_clearance);
  r.number(u, "suspension.", "rebound_clearance", susp.rebound_clearance);
  r.number(u, "suspension.", "stop_linear", susp.stop_linear);
  r.number(u, "suspension.", "stop_cubic", susp.stop_cubic);
}

void read_corners(const SimReader& r, const toml::table& root, std::vector<Corner>& corners) {
  const toml::node* list = root.get("corner");
  if (list == nullptr) return;
  const toml::array* arr = list->as_array();
  if (arr == nullptr || !arr->is_array_of_tables()) r.base().fail(list, "corner", "must be an array of tables [[corner]]");
  corners.clear();
  int i = 0;
  for (const toml::node& n : *arr) {
    const toml::table& t = *n.as_table();
    const std::string where = "corner[" + std::to_string(i++) + "].";
    r.base().only(t, where, {"name", "x", "y", "unsprung_mass"});
    Corner corner;
    r.base().text(t, where, "name", corner.name);
    r.number(&t, where, "x", corner.x);
    r.number(&t, where, "y", corner.y);
    r.number(&t, where, "unsprung_mass", corner.unsprung_mass);
    corners.push_back(corner);
  }
}

}  // namespace

SimConfig parse_sim_config(const std::string& text, const std::string& origin) {
  const toml::table root = config::parse_toml(text, origin);
  const SimReader r(origin);
  SimConfig c;
  r.base().choice(root, "", "plant", {"trailer", "corners"}, c.plant);
  const bool trailer = c.plant == "trailer";
  // Each plant's own tables; the other's are named as such rather than as unknown.
  if (const toml::node* n = root.get(trailer ? "corner" : "axle"))
    r.base().fail(n, trailer ? "corner" : "axle", std::string("belongs to plant = \"") + (trailer ? "corners" : "trailer") + "\"");
  r.base().only(root, "",
                {"plant", "sample_rate_hz", "substeps", "linear", "gravity", "body", "servo", "tire", "suspension",
                 "nodes", trailer ? "axle" : "corner"});
  // Shared keys go to both parameter sets so --plant can switch without a second file.
  for (double* rate : {&c.trailer.sample_rate_hz, &c.corners.sample_rate_hz}) r.number(&root, "", "sample_rate_hz", *rate);
  for (int* sub : {&c.trailer.substeps, &c.corners.substeps}) r.base().integer(root, "", "substeps", 1, 100000, *sub);
  for (bool* lin : {&c.trailer.linear, &c.corners.linear}) r.base().boolean(root, "", "linear", *lin);
  for (double* g : {&c.trailer.gravity, &c.corners.gravity}) r.number(&root, "", "gravity", *g);

  if (trailer) {
    const toml::table* body = r.table(root, "body", {"mass", "roll_inertia"});
    r.number(body, "body.", "mass", c.trailer.body_mass);
    r.number(body, "body.", "roll_inertia", c.trailer.body_roll_inertia);
    const toml::table* axle = r.table(root, "axle", {"mass", "roll_inertia", "track", "spring_track"});
    r.number(axle, "axle.", "mass", c.trailer.axle_mass);
    r.number(axle, "axle.", "roll_inertia", c.trailer.axle_roll_inertia);
    r.number(axle, "axle.", "track", c.trailer.track);
    r.number(axle, "axle.", "spring_track", c.trailer.spring_track);
    read_components(r, root, c.trailer.servo, c.trailer.tire, c.trailer.suspension);
  } else {
    const toml::table* body = r.table(root, "body", {"mass", "roll_inertia", "pitch_inertia"});
    r.number(body, "body.", "mass", c.corners.body_mass);
    r.number(body, "body.", "roll_inertia", c.corners.body_roll_inertia);
    r.number(body, "body.", "pitch_inertia", c.corners.body_pitch_inertia);
    read_components(r, root, c.corners.servo, c.corners.tire, c.corners.suspension);
    read_corners(r, root, c.corners.corners);
  }
  const toml::table* nodes =
      r.table(root, "nodes",
              {"scale_m", "heartbeat_period_ms", "host_heartbeat_timeout_ms", "hold_ramp_ms", "hold_position_m"});
  r.number(nodes, "nodes.", "scale_m", c.nodes.scale_m);
  r.duration_ms(nodes, "nodes.", "heartbeat_period_ms", c.nodes.heartbeat_period);
  r.duration_ms(nodes, "nodes.", "host_heartbeat_timeout_ms", c.nodes.host_heartbeat_timeout);
  r.duration_ms(nodes, "nodes.", "hold_ramp_ms", c.nodes.hold_ramp);
  r.number(nodes, "nodes.", "hold_position_m", c.nodes.hold_position_m);
  if (!(c.nodes.scale_m > 0)) r.base().fail(nodes ? nodes->get("scale_m") : nullptr, "nodes.scale_m", "must be > 0");
  if (c.nodes.heartbeat_period.count() <= 0)
    r.base().fail(nodes ? nodes->get("heartbeat_period_ms") : nullptr, "nodes.heartbeat_period_ms", "must be > 0");
  // Parameter checks with the file's name in front.
  try {
    if (trailer) validate(c.trailer);
    else validate(c.corners);
  } catch (const std::invalid_argument& e) {
    throw config::ConfigFileError(origin + ": " + e.what());
  }
  return c;
}

SimConfig load_sim_config(const std::string& path) {
  io::require_regular_file(path);
  std::ifstream in(path);
  if (!in) throw config::ConfigFileError("cannot open simulator configuration '" + path + "'");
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
