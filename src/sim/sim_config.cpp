#include "rigdrive/sim/sim_config.hpp"

#include "../config/section.hpp"

#include <cmath>

namespace rigdrive::sim {
namespace {

using config::Section;

// Plant parameters are read with finite(): TOML allows inf and nan, a plant does not.

// A time the file gives in milliseconds and the nodes keep in nanoseconds; never negative.
void duration_ms(Section& s, const std::string& key, std::chrono::nanoseconds& out) {
  double ms = static_cast<double>(out.count()) / 1e6;
  s.finite(key, ms);
  if (ms < 0) s.fail(key, "must not be negative");
  out = std::chrono::nanoseconds(static_cast<std::int64_t>(std::llround(ms * 1e6)));
}

void read_components(Section& root, ServoParams& servo, TireParams& tire, SuspensionParams& susp) {
  root.table("servo", [&](Section& s) {
    s.finite("bandwidth_hz", servo.bandwidth_hz);
    s.finite("max_velocity", servo.max_velocity);
    s.finite("stroke_limit", servo.stroke_limit);
  });
  root.table("tire", [&](Section& s) {
    s.finite("stiffness", tire.stiffness);
    s.finite("damping", tire.damping);
  });
  root.table("suspension", [&](Section& s) {
    s.finite("stiffness", susp.stiffness);
    s.finite("damping_compression", susp.damping_compression);
    s.finite("damping_rebound", susp.damping_rebound);
    s.finite("bump_clearance", susp.bump_clearance);
    s.finite("rebound_clearance", susp.rebound_clearance);
    s.finite("stop_linear", susp.stop_linear);
    s.finite("stop_cubic", susp.stop_cubic);
  });
}

void read_trailer(Section& root, TrailerParams& p) {
  root.table("body", [&](Section& s) {
    s.finite("mass", p.body_mass);
    s.finite("roll_inertia", p.body_roll_inertia);
  });
  root.table("axle", [&](Section& s) {
    s.finite("mass", p.axle_mass);
    s.finite("roll_inertia", p.axle_roll_inertia);
    s.finite("track", p.track);
    s.finite("spring_track", p.spring_track);
  });
  read_components(root, p.servo, p.tire, p.suspension);
}

void read_corners(Section& root, CornersParams& p) {
  root.table("body", [&](Section& s) {
    s.finite("mass", p.body_mass);
    s.finite("roll_inertia", p.body_roll_inertia);
    s.finite("pitch_inertia", p.body_pitch_inertia);
  });
  read_components(root, p.servo, p.tire, p.suspension);
  // [[corner]] given replaces the default corners.
  std::vector<Corner> corners;
  const std::size_t n = root.tables("corner", [&](Section& s, std::size_t) {
    Corner corner;
    s.text("name", corner.name);
    s.finite("x", corner.x);
    s.finite("y", corner.y);
    s.finite("unsprung_mass", corner.unsprung_mass);
    corners.push_back(corner);
  });
  if (n > 0) p.corners = std::move(corners);
}

void read_nodes(Section& s, NodeConfig& nodes) {
  s.finite("scale_m", nodes.scale_m);
  duration_ms(s, "heartbeat_period_ms", nodes.heartbeat_period);
  duration_ms(s, "host_heartbeat_timeout_ms", nodes.host_heartbeat_timeout);
  duration_ms(s, "hold_ramp_ms", nodes.hold_ramp);
  s.finite("hold_position_m", nodes.hold_position_m);
  s.refuse_unknown();
  if (!(nodes.scale_m > 0)) s.fail("scale_m", "must be > 0");
  if (nodes.heartbeat_period.count() <= 0) s.fail("heartbeat_period_ms", "must be > 0");
}

SimConfig read(const config::TomlFile& file) {
  SimConfig c;
  Section::read(file, [&](Section& root) {
    root.choice("plant", {"trailer", "corners"}, c.plant);
    const bool trailer = c.plant == "trailer";
    // Each plant's own tables; the other's are named as such rather than as unknown.
    if (trailer) root.refuse("corner", "belongs to plant = \"corners\"");
    else root.refuse("axle", "belongs to plant = \"trailer\"");
    // Shared keys go to both parameter sets so --plant can switch without a second file.
    for (double* rate : {&c.trailer.sample_rate_hz, &c.corners.sample_rate_hz}) root.finite("sample_rate_hz", *rate);
    for (int* sub : {&c.trailer.substeps, &c.corners.substeps}) root.integer("substeps", 1, 100000, *sub);
    for (bool* lin : {&c.trailer.linear, &c.corners.linear}) root.boolean("linear", *lin);
    for (double* g : {&c.trailer.gravity, &c.corners.gravity}) root.finite("gravity", *g);
    if (trailer) read_trailer(root, c.trailer);
    else read_corners(root, c.corners);
    root.table("nodes", [&](Section& s) { read_nodes(s, c.nodes); });
  });
  // Parameter checks with the file's name in front.
  try {
    if (c.plant == "trailer") validate(c.trailer);
    else validate(c.corners);
  } catch (const std::invalid_argument& e) {
    throw config::ConfigFileError(file.origin + ": " + e.what());
  }
  return c;
}

}  // namespace

SimConfig parse_sim_config(const std::string& text, const std::string& origin) {
  return read(config::parse_toml_text(text, origin));
}

SimConfig load_sim_config(const std::string& path) { return read(config::load_toml_file(path)); }

std::unique_ptr<Plant> make_plant(const SimConfig& config, const std::string& plant_override) {
  const std::string kind = plant_override.empty() ? config.plant : plant_override;
  if (kind == "trailer") return std::make_unique<TrailerAxle>(config.trailer);
  if (kind == "corners") return std::make_unique<CornersVehicle>(config.corners);
  throw std::invalid_argument("unknown plant '" + kind + "' (trailer or corners)");
}

}  // namespace rigdrive::sim
