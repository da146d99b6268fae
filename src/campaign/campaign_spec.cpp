#include "rigdrive/campaign/campaign_spec.hpp"

#include "strategy_table.hpp"

#include "../config/section.hpp"

#include <algorithm>
#include <cstdio>
#include <sstream>

namespace rigdrive::campaign {

namespace fs = std::filesystem;

using config::Section;
using config::Zero;

namespace {

// The limit policies by name: the campaign file's limits.policy and `rigdrive campaign --limits`.
const config::Choices<LimitPolicy>& limit_policies() {
  static const config::Choices<LimitPolicy> names{
      {"refuse", LimitPolicy::refuse}, {"clip", LimitPolicy::clip}, {"optimize", LimitPolicy::optimize}};
  return names;
}

// A choice among `values` under the names their own part gives them (to_string).
template <class Enum>
config::Choices<Enum> by_name(std::initializer_list<Enum> values) {
  config::Choices<Enum> out;
  for (Enum v : values) out.emplace_back(to_string(v), v);
  return out;
}

}  // namespace

LimitPolicy parse_limit_policy(const std::string& name) {
  for (const auto& [key, policy] : limit_policies()) {
    if (key == name) return policy;
  }
  throw std::invalid_argument("limit policy must be \"refuse\", \"clip\" or \"optimize\", not \"" + name + "\"");
}

namespace {

fs::path resolve(const fs::path& base, const std::string& p) {
  if (p.empty()) return {};
  const fs::path path(p);
  return path.is_absolute() ? path : (base / path).lexically_normal();
}

// window = "first:last:stride", e.g. "-6:6:2".
void read_window(Section& s, control::RegressorWindow& w) {
  std::string text;
  if (!s.text("window", text)) return;
  int first = 0, last = 0, stride = 0;
  char c1 = 0, c2 = 0;
  std::istringstream in(text);
  if (!(in >> first >> c1 >> last >> c2 >> stride) || c1 != ':' || c2 != ':' || !in.eof()) {
    s.fail("window", "must be \"first:last:stride\" (lags in samples, e.g. \"-6:6:2\"), not \"" + text + "\"");
  }
  w.first_lag = first;
  w.last_lag = last;
  w.stride = stride;
  try {
    control::validate(w);
  } catch (const std::exception& e) {
    s.fail("window", e.what());
  }
}

// gamma = a number >= 0, or "auto" (chosen by GCV).
void read_gamma(Section& s, std::optional<double>& gamma, bool& auto_gamma) {
  if (s.holds_text("gamma")) {
    std::string text;
    s.text("gamma", text);
    if (text != "auto") s.fail("gamma", "must be a number >= 0 or \"auto\"");
    auto_gamma = true;
    return;
  }
  if (double g = 0.0; s.positive("gamma", g, Zero::allowed)) gamma = g;
}

void read_road(Section& s, RoadSpec& road) {
  s.positive("duration_s", road.duration_s);
  s.positive("roughness_m", road.roughness_level);
  s.positive("f_low_hz", road.f_low_hz);
  s.positive("f_high_hz", road.f_high_hz);
  s.number("left_right_coherence", road.left_right_coherence);
  if (road.left_right_coherence < 0.0 || road.left_right_coherence > 1.0) s.fail("left_right_coherence", "must be 0..1");
  s.integer("bumps", 0, 10000, road.bumps);
  s.positive("bump_height_m", road.bump_height, Zero::allowed);
  s.positive("bump_length_s", road.bump_length_s);
  s.integer("seed", 0LL, (1LL << 62), road.seed);
}

// The keys of kind = "fmu"; each is refused for the other kinds, and the other kinds' for it.
void read_fmu_rig(Section& s, const fs::path& base_dir, RigSpec& rig) {
  if (rig.kind != RigKind::fmu) {
    for (const char* key : {"fmu", "inputs", "outputs", "sample_rate_hz", "steps_per_tick", "parameters"}) {
      s.refuse(key, "is for kind = \"fmu\"");
    }
    return;
  }
  for (const char* key : {"sim_config", "plant", "socket"}) s.refuse(key, "is not for kind = \"fmu\"");
  std::string file;
  s.text("fmu", file);
  if (file.empty()) s.fail("fmu", "kind = \"fmu\" needs the FMU file: fmu = \"vehicle.fmu\"");
  rig.fmu = resolve(base_dir, file);
  fmu::PlayerSetup& setup = rig.fmu_setup;
  s.texts("inputs", setup.inputs);
  s.texts("outputs", setup.outputs);
  s.positive("sample_rate_hz", setup.sample_rate_hz);
  s.integer("steps_per_tick", 1, 10000, setup.steps_per_tick);
  s.table("parameters", [&](Section& p) {
    for (const std::string& name : p.keys()) {
      if (p.holds_table(name)) {
        p.fail(name, "is a table: quote a parameter name with dots (\"" + name + ".x\" = 1.0)");
      }
      double value = 0;
      p.number(name, value);
      setup.parameters.emplace_back(name, value);
    }
  });
}

void read_rig(Section& s, const fs::path& base_dir, RigSpec& rig) {
  s.choice("kind", {{"offline", RigKind::offline}, {"daemon", RigKind::daemon}, {"fmu", RigKind::fmu}}, rig.kind);
  read_fmu_rig(s, base_dir, rig);
  std::string sim;
  const bool sim_given = s.text("sim_config", sim);
  rig.sim_config = resolve(base_dir, sim);
  const bool plant_given = s.choice("plant", {"trailer", "corners"}, rig.plant);
  s.text("socket", rig.socket);
  if (rig.kind == RigKind::daemon && (sim_given || plant_given)) {
    s.fail_at(plant_given ? "plant" : "sim_config", "kind",
              "a daemon rig plays on the rig rigdrived drives; sim_config and plant are for kind = \"offline\"");
  }
}

void read_excitation(Section& s, const fs::path& base_dir, ExcitationStep& ex) {
  s.positive_at_most("limit_share", 1.0, ex.limit_share);
  std::string file;
  s.text("file", file);
  ex.file = resolve(base_dir, file);
  signal::ExcitationSpec& spec = ex.spec;
  s.positive("duration_s", spec.duration_s);
  s.positive("f_low_hz", spec.f_low_hz);
  s.positive("f_high_hz", spec.f_high_hz);
  using signal::ExcitationShape;
  s.choice("shape", by_name({ExcitationShape::FlatDisplacement, ExcitationShape::FlatVelocity, ExcitationShape::FlatAcceleration}),
           spec.shape);
  s.positive("corner_hz", spec.corner_hz);
  const bool start_given = s.positive("start_level", spec.start_level);
  const bool end_given = s.positive("end_level", spec.end_level);
  ex.levels_given = start_given || end_given;
  s.positive("taper_s", spec.taper_s, Zero::allowed);
  s.integer("seed", 0LL, (1LL << 62), spec.seed);
  s.refuse_unknown();
  if (!file.empty() && s.size() > 1) {
    s.fail("file", "an existing noise drive takes no generation keys (remove them or the file)");
  }
}

void read_identification(Section& s, IdentificationStep& id) {
  s.integer("kmin", -100000, 100000, id.kmin);
  s.integer("kmax", -100000, 100000, id.kmax);
  using sysid::RegularizerKind;
  s.choice("regularizer",
           by_name({RegularizerKind::None, RegularizerKind::Ridge, RegularizerKind::TimeDecay, RegularizerKind::Band,
                    RegularizerKind::Combined}),
           id.regularizer.kind);
  s.positive("f_low_hz", id.regularizer.f_low_hz, Zero::allowed);
  s.positive("f_up_hz", id.regularizer.f_up_hz);
  s.positive("mu", id.regularizer.mu);
  s.positive("settle_lag_ks", id.regularizer.settle_lag_ks);
  std::optional<double> gamma = id.gamma;
  read_gamma(s, gamma, id.auto_gamma);
  id.gamma = *gamma;
  s.number("holdout", id.holdout);
  if (id.holdout < 0.0 || id.holdout >= 0.9) s.fail("holdout", "must be 0 <= holdout < 0.9");
  s.boolean("frf", id.frf);
  s.integer("frf_segment", 64, 1 << 20, id.frf_segment);
  s.refuse_unknown();
  if (id.kmin > id.kmax) s.fail("kmax", "must be >= kmin");
}

void read_nonlinear(Section& s, NonlinearStep& nl) {
  s.boolean("enabled", nl.enabled);
  read_window(s, nl.window);
  s.positive("C", nl.C);
  s.positive("epsilon", nl.epsilon, Zero::allowed);
  s.integer("points_per_record", 10LL, 1000000LL, nl.points_per_record);
  s.integer("max_points", 10LL, 10000000LL, nl.max_points);
  s.positive("residual_focus", nl.residual_focus, Zero::allowed);
  if (nl.residual_focus > 1.0) s.fail("residual_focus", "must be a share in [0, 1]");
  s.boolean("select", nl.select);
  s.refuse_unknown();
  if (nl.max_points < nl.points_per_record) s.fail("max_points", "must be >= points_per_record");
}

void read_target(Section& s, const fs::path& base_dir, TargetStep& target) {
  std::string file;
  s.text("file", file);
  target.file = resolve(base_dir, file);
  s.boolean("resample", target.resample);
  const bool road = s.table("road", [&](Section& r) {
    if (!file.empty()) s.fail("road", "give either target.file or [target.road], not both");
    target.road = RoadSpec{};
    read_road(r, *target.road);
  });
  s.refuse_unknown();
  if (!road && file.empty()) s.fail_here("needs file = \"DESIRED.rsp\" or a [target.road] table");
}

// gain = G (0 < G <= 1) turns on the gain schedule; its bands and segment follow.
void read_gain(Section& s, IterationStep& it) {
  if (!s.has("gain")) {
    for (const char* k : {"gain_bands_hz", "gain_segment_s"}) s.refuse(k, "needs iteration.gain (the initial gain, in (0, 1])");
    return;
  }
  control::GainSchedule g;
  g.band_edges_hz = {4.0, 12.0};
  g.segment_s = 0.5;
  s.positive("gain", g.initial);
  if (g.initial > 1.0) s.fail("gain", "must be in (0, 1]");
  if (g.min >= g.initial) g.min = g.initial / 64.0;
  s.numbers("gain_bands_hz", g.band_edges_hz);
  for (std::size_t b = 0; b < g.band_edges_hz.size(); ++b) {
    const double lower = b == 0 ? 0.0 : g.band_edges_hz[b - 1];
    if (!(g.band_edges_hz[b] > lower + g.transition_hz)) {
      s.fail("gain_bands_hz", "band edges must rise by more than " + std::to_string(g.transition_hz) + " Hz");
    }
  }
  s.positive("gain_segment_s", g.segment_s, Zero::allowed);
  it.gain = g;
}

void read_iteration(Section& s, IterationStep& it) {
  s.texts("strategies", it.strategies);
  if (it.strategies.empty()) s.fail("strategies", "needs at least one strategy");
  for (const auto& name : it.strategies) {
    try {
      strategy_kind(name);
    } catch (const std::invalid_argument& e) {
      s.fail("strategies", e.what());
    }
    // Run twice, the same strategy asks for the same drives and adds nothing but rig time.
    if (std::count(it.strategies.begin(), it.strategies.end(), name) > 1) {
      s.fail("strategies", "strategy \"" + name + "\" is listed twice");
    }
  }
  s.integer("max_iterations", 0, 1000, it.max_iterations);
  s.positive("tau", it.tau);
  s.positive("band_low_hz", it.band_low_hz, Zero::allowed);
  s.positive("band_high_hz", it.band_high_hz);
  s.numbers("weights", it.weights);
  for (double w : it.weights) {
    if (!(w > 0.0 && w <= 2.0)) s.fail("weights", "each weight must be in (0, 2]");
  }
  s.positive("damage_exponent", it.damage_exponent);
  if (std::vector<double> band; s.numbers("damage_band", band)) {
    if (band.size() != 2 || !(band[0] > 0.0 && band[1] >= band[0])) {
      s.fail("damage_band", "must be [low, high] with 0 < low <= high, e.g. [0.8, 1.25]");
    }
    it.damage_band = std::pair{band[0], band[1]};
  }
  read_gain(s, it);
  s.refuse_unknown();
  if (it.band_high_hz <= it.band_low_hz) s.fail("band_high_hz", "must be above band_low_hz");
}

void read_forward(Section& s, ForwardStep& f) {
  if (int taps = 0; s.integer("taps", 0, 100000, taps)) f.taps = taps;
  read_gamma(s, f.gamma, f.auto_gamma);
  s.positive("lambda", f.lambda, Zero::allowed);
  s.integer("difference_order", 0, 2, f.difference_order);
}

// [frequency_wls]: the ridge's start and its bounds, the weights' power and the band steps. The
// steps are frequencies the first proposals stop at, so they rise and lie inside the band those
// proposals correct, [iteration]'s.
void read_frequency_wls(Section& s, const IterationStep& it, control::FrequencyWlsOptions& o) {
  const bool lambda_given = s.positive_finite("lambda", o.lambda);
  s.positive_finite("power", o.power, Zero::allowed);
  s.boolean("adapt", o.adapt);
  s.boolean("trust_first", o.trust_first);
  const bool min_given = s.positive_finite("lambda_min", o.lambda_min);
  s.positive_finite("lambda_max", o.lambda_max);
  s.numbers("band_steps_hz", o.band_steps);
  s.refuse_unknown();
  auto num = [](double x) {
    char text[32];
    std::snprintf(text, sizeof text, "%g", x);
    return std::string(text);
  };
  if (o.lambda_max < o.lambda_min) {
    s.fail("lambda_max", "must be >= lambda_min (" + num(o.lambda_min) + (min_given ? "" : ", the default") + ")");
  }
  if (o.lambda < o.lambda_min || o.lambda > o.lambda_max) {
    const std::string where = lambda_given ? "lambda" : o.lambda < o.lambda_min ? "lambda_min" : "lambda_max";
    s.fail(where, "lambda (" + num(o.lambda) + (lambda_given ? "" : ", the default") + ") must be within [lambda_min, lambda_max] = [" +
                      num(o.lambda_min) + ", " + num(o.lambda_max) + "]");
  }
  for (std::size_t k = 0; k < o.band_steps.size(); ++k) {
    const double f = o.band_steps[k];
    if (!(f > it.band_low_hz && f < it.band_high_hz)) {
      s.fail("band_steps_hz", "each step must lie inside iteration's band (" + num(it.band_low_hz) + ", " + num(it.band_high_hz) +
                                  ") Hz, not " + num(f));
    }
    if (k > 0 && !(f > o.band_steps[k - 1])) s.fail("band_steps_hz", "the steps must rise: " + num(f) + " after " + num(o.band_steps[k - 1]));
  }
}

// [stretch_newton]: the trigger, the horizons and the short plays (control/stretch_newton.hpp).
// Each key is checked here as control::validate checks it, so that a bad value is named with its
// line before anything plays, not when the strategy is made after the noise run.
void read_stretch_newton(Section& s, control::StretchNewtonOptions& o) {
  s.positive_finite("above_tau", o.above_tau, Zero::allowed);
  s.integer("between", 1, 1000, o.between);
  s.boolean("mild_linear", o.mild_linear);
  s.integer("krylov", 1, 1000, o.krylov);
  s.positive_finite("probe_step", o.probe_step);
  s.positive_finite("lead_in_s", o.lead_in_s, Zero::allowed);
  s.positive_finite("back_s", o.back_s, Zero::allowed);
  s.positive_finite("ramp_s", o.ramp_s);
  s.positive_finite("settle_s", o.settle_s, Zero::allowed);
  s.positive_finite("horizon_step_s", o.horizon_step_s);
  s.positive_finite("horizon_lead_s", o.horizon_lead_s, Zero::allowed);
  s.positive_finite("horizon_tail_s", o.horizon_tail_s, Zero::allowed);
  s.positive_finite("smooth_s", o.smooth_s);
  s.positive_finite("share", o.share);
  s.integer("stretches", 1, 1000, o.stretches);
  s.integer("first_stretches", 1, 1000, o.first_stretches);
  s.positive_finite("gap_s", o.gap_s, Zero::allowed);
  s.positive_finite("min_stretch_share", o.min_stretch_share, Zero::allowed);
  s.positive_finite("taper_s", o.taper_s, Zero::allowed);
  s.refuse_unknown();
  if (!(o.probe_step < 1)) s.fail("probe_step", "must be below 1 (a share of the drive on the stretch)");
  if (!(o.share < 1)) s.fail("share", "must be below 1 (a share of the error's peak)");
  if (!(o.min_stretch_share < 1)) s.fail("min_stretch_share", "must be below 1 (a share of the error energy)");
}

void read_limits(Section& s, const fs::path& base_dir, RigKind rig, LimitsStep& limits) {
  const bool policy_given = s.choice("policy", limit_policies(), limits.policy);
  std::string rig_config;
  s.text("rig_config", rig_config);
  limits.rig_config = resolve(base_dir, rig_config);
  s.refuse_unknown();
  // rigdrived says its own limits (its `limits` request); any other rig needs them named. The
  // default policy applies where limits are known; one asked for by name needs them.
  if (policy_given && limits.policy != LimitPolicy::refuse && rig_config.empty() && rig != RigKind::daemon) {
    s.fail("policy", "clip and optimize need the actuators' limits: rig_config = \"rigdrive.toml\"");
  }
}

CampaignSpec read(const config::TomlFile& file, const fs::path& base_dir) {
  CampaignSpec c;
  // The demo's noise unless said otherwise: flat velocity above 5 Hz keeps it inside the servo
  // valves' flow; 180 s is enough for k = -100..200 on two channels.
  c.excitation.spec.duration_s = 180.0;
  c.excitation.spec.shape = signal::ExcitationShape::FlatVelocity;
  c.identification.regularizer.kind = sysid::RegularizerKind::Band;
  c.source_text = file.text;
  Section::read(file, [&](Section& root) {
    std::string directory;
    root.table("campaign", [&](Section& s) {
      s.text("name", c.name);
      if (c.name.empty() || c.name.find('/') != std::string::npos) s.fail("name", "must be a non-empty name without '/'");
      s.text("directory", directory);
    });
    c.directory = resolve(base_dir, directory.empty() ? c.name : directory);
    root.table("rig", [&](Section& s) { read_rig(s, base_dir, c.rig); });

    root.table("excitation", [&](Section& s) { read_excitation(s, base_dir, c.excitation); });
    if (c.excitation.file.empty()) {
      try {
        signal::validate(c.excitation.spec);
      } catch (const std::exception& e) {
        root.fail("excitation", e.what());
      }
    }

    root.table("identification", [&](Section& s) { read_identification(s, c.identification); });
    sysid::Regularizer& reg = c.identification.regularizer;
    if (reg.kind == sysid::RegularizerKind::Band && reg.f_up_hz <= 0.0) {
      reg.f_low_hz = c.excitation.spec.f_low_hz;
      reg.f_up_hz = c.excitation.spec.f_high_hz;
    }

    root.table("nonlinear", [&](Section& s) { read_nonlinear(s, c.nonlinear); });
    if (!root.table("target", [&](Section& s) { read_target(s, base_dir, c.target); })) c.target.road = RoadSpec{};

    root.table("iteration", [&](Section& s) { read_iteration(s, c.iteration); });
    for (const auto& name : c.iteration.strategies) {
      const StrategyKind& kind = strategy_kind(name);
      if (kind.needs_frf && !c.identification.frf) {
        root.fail_at("identification", "identification.frf", "strategy \"" + name + "\" needs frf = true");
      }
      if (kind.psi == PsiUse::required && !c.nonlinear.enabled) {
        root.fail_at("nonlinear", "nonlinear.enabled", "strategy \"" + name + "\" needs the nonlinear part (enabled = true)");
      }
    }

    root.table("forward", [&](Section& s) { read_forward(s, c.forward); });
    root.table("frequency_wls", [&](Section& s) { read_frequency_wls(s, c.iteration, c.frequency_wls); });
    root.table("stretch_newton", [&](Section& s) { read_stretch_newton(s, c.stretch_newton); });
    c.stretch_newton.tau = c.iteration.tau;
    root.table("limits", [&](Section& s) { read_limits(s, base_dir, c.rig.kind, c.limits); });
    root.table("lcm", [&](Section& s) { s.text("url", c.lcm_url); });
  });
  if (c.rig.kind == RigKind::fmu) {
    c.rig.fmu_names_drive = c.excitation.file;
    c.rig.fmu_names_target = c.target.file;
  }
  return c;
}

}  // namespace

CampaignSpec parse_campaign_spec(const std::string& toml_text, const std::string& origin, const fs::path& base_dir) {
  return read(config::parse_toml_text(toml_text, origin), base_dir);
}

CampaignSpec load_campaign_spec(const fs::path& path) {
  CampaignSpec spec = read(config::load_toml_file(path.string()), fs::absolute(path).parent_path());
  spec.source = fs::absolute(path);
  return spec;
}

}  // namespace rigdrive::campaign
