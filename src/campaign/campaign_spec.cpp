#include "rigdrive/campaign/campaign_spec.hpp"

#include "strategy_table.hpp"

#include "rigdrive/io/atomic_file.hpp"
#include "../config/toml_reader.hpp"

#include <algorithm>
#include <fstream>
#include <sstream>

namespace rigdrive::campaign {

namespace fs = std::filesystem;

LimitPolicy parse_limit_policy(const std::string& name) {
  if (name == "refuse") return LimitPolicy::refuse;
  if (name == "clip") return LimitPolicy::clip;
  if (name == "optimize") return LimitPolicy::optimize;
  throw std::invalid_argument("limit policy must be \"refuse\", \"clip\" or \"optimize\", not \"" + name + "\"");
}

namespace {

fs::path resolve(const fs::path& base, const std::string& p) {
  if (p.empty()) return {};
  const fs::path path(p);
  return path.is_absolute() ? path : (base / path).lexically_normal();
}

// "first:last:stride", e.g. "-6:6:2".
control::RegressorWindow parse_window(const config::TomlReader& r, const toml::table& t, const std::string& key) {
  std::string text;
  r.text(t, "nonlinear.", key, text);
  control::RegressorWindow w;
  int first = 0, last = 0, stride = 0;
  char c1 = 0, c2 = 0;
  std::istringstream in(text);
  if (!(in >> first >> c1 >> last >> c2 >> stride) || c1 != ':' || c2 != ':' || !in.eof()) {
    r.fail(t.get(key), "nonlinear." + key, "must be \"first:last:stride\" (lags in samples, e.g. \"-6:6:2\"), not \"" + text + "\"");
  }
  w.first_lag = first;
  w.last_lag = last;
  w.stride = stride;
  try {
    control::validate(w);
  } catch (const std::exception& e) {
    r.fail(t.get(key), "nonlinear." + key, e.what());
  }
  return w;
}

void read_road(const config::TomlReader& r, const toml::table& t, RoadSpec& road) {
  const std::string p = "target.road.";
  r.only(t, p, {"duration_s", "roughness_m", "f_low_hz", "f_high_hz", "left_right_coherence", "bumps", "bump_height_m",
                "bump_length_s", "seed"});
  r.positive(t, p, "duration_s", road.duration_s);
  r.positive(t, p, "roughness_m", road.roughness_level);
  r.positive(t, p, "f_low_hz", road.f_low_hz);
  r.positive(t, p, "f_high_hz", road.f_high_hz);
  r.number(t, p, "left_right_coherence", road.left_right_coherence);
  if (road.left_right_coherence < 0.0 || road.left_right_coherence > 1.0) {
    r.fail(t.get("left_right_coherence"), p + "left_right_coherence", "must be 0..1");
  }
  r.integer(t, p, "bumps", 0, 10000, road.bumps);
  r.positive(t, p, "bump_height_m", road.bump_height, true);
  r.positive(t, p, "bump_length_s", road.bump_length_s);
  long long seed = static_cast<long long>(road.seed);
  r.integer(t, p, "seed", 0LL, (1LL << 62), seed);
  road.seed = static_cast<std::uint64_t>(seed);
}

// [iteration] gain = G (0 < G <= 1) turns on the gain schedule; its bands and segment follow.
void read_gain(const config::TomlReader& r, const toml::table& t, IterationStep& it) {
  const std::string p = "iteration.";
  if (!t.contains("gain")) {
    for (const char* k : {"gain_bands_hz", "gain_segment_s"}) {
      if (t.contains(k)) r.fail(t.get(k), p + k, "needs iteration.gain (the initial gain, in (0, 1])");
    }
    return;
  }
  control::GainSchedule g;
  g.band_edges_hz = {4.0, 12.0};
  g.segment_s = 0.5;
  r.positive(t, p, "gain", g.initial);
  if (g.initial > 1.0) r.fail(t.get("gain"), p + "gain", "must be in (0, 1]");
  if (g.min >= g.initial) g.min = g.initial / 64.0;
  r.numbers(t, p, "gain_bands_hz", g.band_edges_hz);
  for (std::size_t b = 0; b < g.band_edges_hz.size(); ++b) {
    const double lower = b == 0 ? 0.0 : g.band_edges_hz[b - 1];
    if (!(g.band_edges_hz[b] > lower + g.transition_hz)) {
      r.fail(t.get("gain_bands_hz"), p + "gain_bands_hz", "band edges must rise by more than " + std::to_string(g.transition_hz) + " Hz");
    }
  }
  r.positive(t, p, "gain_segment_s", g.segment_s, true);
  it.gain = g;
}

// The keys of kind = "fmu"; each is refused for the other kinds.
void read_fmu_rig(const config::TomlReader& r, const toml::table& t, const fs::path& base_dir, RigSpec& rig) {
  const bool is_fmu = rig.kind == RigKind::fmu;
  for (const char* key : {"fmu", "inputs", "outputs", "sample_rate_hz", "steps_per_tick", "parameters"}) {
    if (!is_fmu && t.contains(key)) r.fail(t.get(key), std::string("rig.") + key, "is for kind = \"fmu\"");
  }
  if (!is_fmu) return;
  for (const char* key : {"sim_config", "plant", "socket"}) {
    if (t.contains(key)) r.fail(t.get(key), std::string("rig.") + key, "is not for kind = \"fmu\"");
  }
  std::string file;
  r.text(t, "rig.", "fmu", file);
  if (file.empty()) r.fail(&t, "rig.fmu", "kind = \"fmu\" needs the FMU file: fmu = \"vehicle.fmu\"");
  rig.fmu = resolve(base_dir, file);
  fmu::PlayerSetup& s = rig.fmu_setup;
  r.texts(t, "rig.", "inputs", s.inputs);
  r.texts(t, "rig.", "outputs", s.outputs);
  r.positive(t, "rig.", "sample_rate_hz", s.sample_rate_hz);
  r.integer(t, "rig.", "steps_per_tick", 1, 10000, s.steps_per_tick);
  if (const toml::table* p = r.table(t, "rig.", "parameters")) {
    for (const auto& [key, node] : *p) {
      const std::string name(key.str());
      double value = 0;
      if (node.is_table()) {
        r.fail(&node, "rig.parameters." + name, "is a table: quote a parameter name with dots (\"" + name + ".x\" = 1.0)");
      }
      if (!node.is_number()) r.fail(&node, "rig.parameters." + name, "must be a number (the parameter's start value)");
      r.number(*p, "rig.parameters.", name, value);
      s.parameters.emplace_back(name, value);
    }
  }
}

}  // namespace

CampaignSpec parse_campaign_spec(const std::string& toml_text, const std::string& origin, const fs::path& base_dir) {
  const toml::table root = config::parse_toml(toml_text, origin);
  const config::TomlReader r(origin);
  r.only(root, "", {"campaign", "rig", "excitation", "identification", "nonlinear", "target", "iteration", "forward",
                   "limits", "lcm"});
  CampaignSpec c;
  c.source_text = toml_text;
  std::string directory;
  if (const toml::table* t = r.table(root, "", "campaign")) {
    r.only(*t, "campaign.", {"name", "directory"});
    r.text(*t, "campaign.", "name", c.name);
    if (c.name.empty() || c.name.find('/') != std::string::npos) r.fail(t->get("name"), "campaign.name", "must be a non-empty name without '/'");
    r.text(*t, "campaign.", "directory", directory);
  }
  c.directory = resolve(base_dir, directory.empty() ? c.name : directory);

  if (const toml::table* t = r.table(root, "", "rig")) {
    r.only(*t, "rig.", {"kind", "sim_config", "plant", "socket", "fmu", "inputs", "outputs", "sample_rate_hz",
                        "steps_per_tick", "parameters"});
    std::string kind = "offline";
    r.choice(*t, "rig.", "kind", {"offline", "daemon", "fmu"}, kind);
    c.rig.kind = kind == "offline" ? RigKind::offline : kind == "daemon" ? RigKind::daemon : RigKind::fmu;
    read_fmu_rig(r, *t, base_dir, c.rig);
    std::string sim;
    r.text(*t, "rig.", "sim_config", sim);
    c.rig.sim_config = resolve(base_dir, sim);
    r.choice(*t, "rig.", "plant", {"trailer", "corners"}, c.rig.plant);
    r.text(*t, "rig.", "socket", c.rig.socket);
    if (c.rig.kind == RigKind::daemon && (t->contains("sim_config") || t->contains("plant"))) {
      r.fail(t->get(t->contains("plant") ? "plant" : "sim_config"), "rig.kind",
             "a daemon rig plays on the rig rigdrived drives; sim_config and plant are for kind = \"offline\"");
    }
  }

  // The demo's noise unless said otherwise: flat velocity above 5 Hz keeps it inside the servo
  // valves' flow; 180 s is enough for k = -100..200 on two channels.
  c.excitation.spec.duration_s = 180.0;
  c.excitation.spec.shape = signal::ExcitationShape::FlatVelocity;
  if (const toml::table* t = r.table(root, "", "excitation")) {
    const std::string p = "excitation.";
    r.only(*t, p, {"file", "duration_s", "f_low_hz", "f_high_hz", "shape", "corner_hz", "start_level", "end_level",
                   "taper_s", "seed", "limit_share"});
    c.excitation.levels_given = t->contains("start_level") || t->contains("end_level");
    r.positive_at_most(*t, p, "limit_share", 1.0, c.excitation.limit_share);
    std::string file;
    r.text(*t, p, "file", file);
    c.excitation.file = resolve(base_dir, file);
    signal::ExcitationSpec& s = c.excitation.spec;
    r.positive(*t, p, "duration_s", s.duration_s);
    r.positive(*t, p, "f_low_hz", s.f_low_hz);
    r.positive(*t, p, "f_high_hz", s.f_high_hz);
    std::string shape = "velocity";
    r.choice(*t, p, "shape", {"displacement", "velocity", "acceleration"}, shape);
    s.shape = signal::parse_excitation_shape(shape);
    r.positive(*t, p, "corner_hz", s.corner_hz);
    r.positive(*t, p, "start_level", s.start_level);
    r.positive(*t, p, "end_level", s.end_level);
    r.positive(*t, p, "taper_s", s.taper_s, true);
    long long seed = static_cast<long long>(s.seed);
    r.integer(*t, p, "seed", 0LL, (1LL << 62), seed);
    s.seed = static_cast<std::uint64_t>(seed);
    if (!file.empty() && t->size() > 1) {
      r.fail(t->get("file"), p + "file", "an existing noise drive takes no generation keys (remove them or the file)");
    }
  }
  if (c.excitation.file.empty()) {
    try {
      signal::validate(c.excitation.spec);
    } catch (const std::exception& e) {
      r.fail(root.get("excitation"), "excitation", e.what());
    }
  }

  if (const toml::table* t = r.table(root, "", "identification")) {
    const std::string p = "identification.";
    r.only(*t, p, {"kmin", "kmax", "regularizer", "f_low_hz", "f_up_hz", "mu", "settle_lag_ks", "gamma", "holdout", "frf",
                   "frf_segment"});
    IdentificationStep& id = c.identification;
    r.integer(*t, p, "kmin", -100000, 100000, id.kmin);
    r.integer(*t, p, "kmax", -100000, 100000, id.kmax);
    if (id.kmin > id.kmax) r.fail(t->get("kmax"), p + "kmax", "must be >= kmin");
    std::string reg = "band";
    r.choice(*t, p, "regularizer", {"none", "ridge", "decay", "band", "combined"}, reg);
    id.regularizer.kind = sysid::parse_regularizer_kind(reg);
    r.positive(*t, p, "f_low_hz", id.regularizer.f_low_hz, true);
    r.positive(*t, p, "f_up_hz", id.regularizer.f_up_hz);
    r.positive(*t, p, "mu", id.regularizer.mu);
    r.positive(*t, p, "settle_lag_ks", id.regularizer.settle_lag_ks);
    if (const toml::node* g = t->get("gamma"); g != nullptr && g->is_string()) {
      if (*g->value<std::string>() != "auto") r.fail(g, p + "gamma", "must be a number >= 0 or \"auto\"");
      id.auto_gamma = true;
    } else {
      r.positive(*t, p, "gamma", id.gamma, true);
    }
    r.number(*t, p, "holdout", id.holdout);
    if (id.holdout < 0.0 || id.holdout >= 0.9) r.fail(t->get("holdout"), p + "holdout", "must be 0 <= holdout < 0.9");
    r.boolean(*t, p, "frf", id.frf);
    r.integer(*t, p, "frf_segment", 64, 1 << 20, id.frf_segment);
  } else {
    c.identification.regularizer.kind = sysid::RegularizerKind::Band;
  }
  if (c.identification.regularizer.kind == sysid::RegularizerKind::Band && c.identification.regularizer.f_up_hz <= 0.0) {
    c.identification.regularizer.f_low_hz = c.excitation.spec.f_low_hz;
    c.identification.regularizer.f_up_hz = c.excitation.spec.f_high_hz;
  }

  if (const toml::table* t = r.table(root, "", "nonlinear")) {
    const std::string p = "nonlinear.";
    r.only(*t, p, {"enabled", "window", "C", "epsilon", "points_per_record", "max_points", "residual_focus", "select"});
    NonlinearStep& nl = c.nonlinear;
    r.boolean(*t, p, "enabled", nl.enabled);
    if (t->contains("window")) nl.window = parse_window(r, *t, "window");
    r.positive(*t, p, "C", nl.C);
    r.positive(*t, p, "epsilon", nl.epsilon, true);
    r.integer(*t, p, "points_per_record", 10LL, 1000000LL, nl.points_per_record);
    r.integer(*t, p, "max_points", 10LL, 10000000LL, nl.max_points);
    if (nl.max_points < nl.points_per_record) r.fail(t->get("max_points"), p + "max_points", "must be >= points_per_record");
    r.positive(*t, p, "residual_focus", nl.residual_focus, true);
    if (nl.residual_focus > 1.0) r.fail(t->get("residual_focus"), p + "residual_focus", "must be a share in [0, 1]");
    r.boolean(*t, p, "select", nl.select);
  }

  if (const toml::table* t = r.table(root, "", "target")) {
    const std::string p = "target.";
    r.only(*t, p, {"file", "resample", "road"});
    std::string file;
    r.text(*t, p, "file", file);
    c.target.file = resolve(base_dir, file);
    r.boolean(*t, p, "resample", c.target.resample);
    if (const toml::table* road = r.table(*t, p, "road")) {
      if (!file.empty()) r.fail(t->get("road"), p + "road", "give either target.file or [target.road], not both");
      c.target.road = RoadSpec{};
      read_road(r, *road, *c.target.road);
    } else if (file.empty()) {
      r.fail(t, "target", "needs file = \"DESIRED.rsp\" or a [target.road] table");
    }
  } else {
    c.target.road = RoadSpec{};
  }

  if (const toml::table* t = r.table(root, "", "iteration")) {
    const std::string p = "iteration.";
    r.only(*t, p, {"strategies", "max_iterations", "tau", "band_low_hz", "band_high_hz", "weights", "damage_exponent", "damage_band",
                   "gain", "gain_bands_hz", "gain_segment_s"});
    IterationStep& it = c.iteration;
    r.texts(*t, p, "strategies", it.strategies);
    if (it.strategies.empty()) r.fail(t->get("strategies"), p + "strategies", "needs at least one strategy");
    for (const auto& s : it.strategies) {
      try {
        strategy_kind(s);
      } catch (const std::invalid_argument& e) {
        r.fail(t->get("strategies"), p + "strategies", e.what());
      }
      // Run twice, the same strategy asks for the same drives and adds nothing but rig time.
      if (std::count(it.strategies.begin(), it.strategies.end(), s) > 1) {
        r.fail(t->get("strategies"), p + "strategies", "strategy \"" + s + "\" is listed twice");
      }
    }
    r.integer(*t, p, "max_iterations", 0, 1000, it.max_iterations);
    r.positive(*t, p, "tau", it.tau);
    r.positive(*t, p, "band_low_hz", it.band_low_hz, true);
    r.positive(*t, p, "band_high_hz", it.band_high_hz);
    if (it.band_high_hz <= it.band_low_hz) r.fail(t->get("band_high_hz"), p + "band_high_hz", "must be above band_low_hz");
    r.numbers(*t, p, "weights", it.weights);
    for (double w : it.weights) {
      if (!(w > 0.0 && w <= 2.0)) r.fail(t->get("weights"), p + "weights", "each weight must be in (0, 2]");
    }
    r.positive(*t, p, "damage_exponent", it.damage_exponent);
    std::vector<double> band;
    r.numbers(*t, p, "damage_band", band);
    if (t->get("damage_band")) {
      if (band.size() != 2 || !(band[0] > 0.0 && band[1] >= band[0])) {
        r.fail(t->get("damage_band"), p + "damage_band", "must be [low, high] with 0 < low <= high, e.g. [0.8, 1.25]");
      }
      it.damage_band = std::pair{band[0], band[1]};
    }
    read_gain(r, *t, it);
  }
  for (const auto& s : c.iteration.strategies) {
    const StrategyKind& kind = strategy_kind(s);
    if (kind.needs_frf && !c.identification.frf) {
      r.fail(root.get("identification"), "identification.frf", "strategy \"" + s + "\" needs frf = true");
    }
    if (kind.psi == PsiUse::required && !c.nonlinear.enabled) {
      r.fail(root.get("nonlinear"), "nonlinear.enabled", "strategy \"" + s + "\" needs the nonlinear part (enabled = true)");
    }
  }

  if (const toml::table* t = r.table(root, "", "forward")) {
    const std::string p = "forward.";
    r.only(*t, p, {"taps", "gamma", "lambda", "difference_order"});
    ForwardStep& f = c.forward;
    if (t->contains("taps")) {
      int taps = 0;
      r.integer(*t, p, "taps", 0, 100000, taps);
      f.taps = taps;
    }
    if (const toml::node* g = t->get("gamma"); g != nullptr && g->is_string()) {
      if (*g->value<std::string>() != "auto") r.fail(g, p + "gamma", "must be a number >= 0 or \"auto\"");
      f.auto_gamma = true;
    } else if (g != nullptr) {
      double gamma = 0.0;
      r.positive(*t, p, "gamma", gamma, true);
      f.gamma = gamma;
    }
    r.positive(*t, p, "lambda", f.lambda, true);
    r.integer(*t, p, "difference_order", 0, 2, f.difference_order);
  }

  if (const toml::table* t = r.table(root, "", "limits")) {
    r.only(*t, "limits.", {"policy", "rig_config"});
    std::string policy = "optimize";
    r.choice(*t, "limits.", "policy", {"refuse", "clip", "optimize"}, policy);
    c.limits.policy = parse_limit_policy(policy);
    std::string rig_config;
    r.text(*t, "limits.", "rig_config", rig_config);
    c.limits.rig_config = resolve(base_dir, rig_config);
    // rigdrived says its own limits (its `limits` request); any other rig needs them named. The
    // default policy applies where limits are known; one asked for by name needs them.
    if (t->contains("policy") && c.limits.policy != LimitPolicy::refuse && rig_config.empty() &&
        c.rig.kind != RigKind::daemon) {
      r.fail(t->get("policy"), "limits.policy", "clip and optimize need the actuators' limits: rig_config = \"rigdrive.toml\"");
    }
  }

  if (const toml::table* t = r.table(root, "", "lcm")) {
    r.only(*t, "lcm.", {"url"});
    r.text(*t, "lcm.", "url", c.lcm_url);
  }
  if (c.rig.kind == RigKind::fmu) {
    c.rig.fmu_names_drive = c.excitation.file;
    c.rig.fmu_names_target = c.target.file;
  }
  return c;
}

CampaignSpec load_campaign_spec(const fs::path& path) {
  io::require_regular_file(path.string());
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path.string() + ": cannot open the campaign file");
  std::stringstream buffer;
  buffer << in.rdbuf();
  CampaignSpec spec = parse_campaign_spec(buffer.str(), path.string(), fs::absolute(path).parent_path());
  spec.source = fs::absolute(path);
  return spec;
}

}  // namespace rigdrive::campaign
