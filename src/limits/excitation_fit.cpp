#include "rigdrive/limits/excitation_fit.hpp"

#include <cstdio>
#include <stdexcept>

namespace rigdrive::limits {

namespace {

struct Worst {
  double use = 0.0;
  std::string what;  // "velocity of LEFT_Z (max_velocity_m_s 1)"
};

Worst worst_use(const signal::TimeHistory& noise, const std::vector<ActuatorLimits>& limits) {
  const std::vector<LimitUse> use = limit_use(noise, limits);
  Worst w;
  char text[160];
  for (std::size_t i = 0; i < use.size(); ++i) {
    const LimitUse& u = use[i];
    const ActuatorLimits& a = limits[i];
    const struct {
      double use;
      const char* name;
      const char* key;
      double limit;
    } cases[] = {{u.stroke, "stroke", "stroke_min_m/stroke_max_m", a.stroke_max_m},
                 {u.velocity, "velocity", "max_velocity_m_s", a.max_velocity_m_s},
                 {u.acceleration, "acceleration", "max_acceleration_m_s2", a.max_acceleration_m_s2}};
    for (const auto& c : cases) {
      if (c.use > w.use) {
        w.use = c.use;
        if (c.name == std::string("stroke")) {
          std::snprintf(text, sizeof text, "stroke of %s (%g..%g)", u.actuator.c_str(), a.stroke_min_m, a.stroke_max_m);
        } else {
          std::snprintf(text, sizeof text, "%s of %s (%s %g)", c.name, u.actuator.c_str(), c.key, c.limit);
        }
        w.what = text;
      }
    }
  }
  return w;
}

void check_share(double share) {
  if (!(share > 0.0 && share <= 1.0)) {
    throw std::invalid_argument("noise sized to the limits: the share of the limits must be in (0, 1], got " +
                                std::to_string(share));
  }
}

}  // namespace

std::string FittedExcitation::describe() const {
  char text[320];
  std::snprintf(text, sizeof text, "+-%.4g rising to +-%.4g %s, %.0f %% of the %s", spec.start_level, spec.end_level,
                spec.unit.c_str(), 100.0 * share, binding.c_str());
  return text;
}

FittedExcitation fit_excitation(const signal::ExcitationSpec& spec, const std::vector<ActuatorLimits>& limits,
                                double share) {
  check_share(share);
  const Worst w = worst_use(signal::generate_excitation(spec), limits);
  if (!(w.use > 0.0)) throw std::invalid_argument("noise sized to the limits: the noise is zero everywhere");
  FittedExcitation f;
  f.share = share;
  f.scale = share / w.use;
  f.binding = w.what;
  f.spec = spec;
  f.spec.start_level *= f.scale;
  f.spec.end_level *= f.scale;
  return f;
}

void require_excitation_fits(const signal::ExcitationSpec& spec, const std::vector<ActuatorLimits>& limits,
                             double share) {
  check_share(share);
  const Worst w = worst_use(signal::generate_excitation(spec), limits);
  if (w.use <= 1.0) return;
  char text[400];
  std::snprintf(text, sizeof text,
                "the noise at +-%g rising to +-%g %s asks %.0f %% of the %s; the largest end level within %.0f %% of "
                "the limits is %.4g (start %.4g)",
                spec.start_level, spec.end_level, spec.unit.c_str(), 100.0 * w.use, w.what.c_str(), 100.0 * share,
                spec.end_level * share / w.use, spec.start_level * share / w.use);
  throw std::invalid_argument(text);
}

}  // namespace rigdrive::limits
