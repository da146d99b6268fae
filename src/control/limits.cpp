#include "rigdrive/control/limits.hpp"

#include <cmath>
#include <cstdio>

namespace rigdrive::control {

std::string LimitViolation::describe() const {
  char text[320];
  if (limit == "finite") {
    std::snprintf(text, sizeof text, "drive channel %lld (%s) sample %lld is not a finite number",
                  static_cast<long long>(channel + 1), channel_name.c_str(), static_cast<long long>(sample));
  } else {
    std::snprintf(text, sizeof text, "drive channel %lld (%s) sample %lld exceeds the %s limit: |%g| > %g",
                  static_cast<long long>(channel + 1), channel_name.c_str(), static_cast<long long>(sample),
                  limit.c_str(), value, allowed);
  }
  return text;
}

std::optional<LimitViolation> check_limits(const signal::TimeHistory& drive, const std::vector<ActuatorLimits>& limits) {
  if (limits.empty()) throw std::invalid_argument("limit check: no actuator limits given");
  if (limits.size() != 1 && static_cast<Eigen::Index>(limits.size()) != drive.channels()) {
    throw std::invalid_argument("limit check: " + std::to_string(limits.size()) + " actuator limits for " +
                                std::to_string(drive.channels()) + " drive channels");
  }
  const double fs = drive.sample_rate();
  std::optional<LimitViolation> first;
  auto note = [&](Eigen::Index c, Eigen::Index i, const char* what, double value, double allowed) {
    if (!first || i < first->sample) first = LimitViolation{c, i, what, value, allowed, drive.info(c).name};
  };
  for (Eigen::Index c = 0; c < drive.channels(); ++c) {
    const ActuatorLimits& lim = limits.size() == 1 ? limits[0] : limits[static_cast<std::size_t>(c)];
    const auto x = drive.channel(c);
    for (Eigen::Index i = 0; i < x.size(); ++i) {
      if (first && i >= first->sample) break;
      if (!std::isfinite(x[i])) { note(c, i, "finite", x[i], 0.0); break; }
      if (std::abs(x[i]) > lim.stroke) { note(c, i, "stroke", x[i], lim.stroke); break; }
      if (i > 0 && i + 1 < x.size() && std::isfinite(x[i + 1])) {
        const double v = (x[i + 1] - x[i - 1]) * fs / 2.0;
        if (std::abs(v) > lim.velocity) { note(c, i, "velocity", v, lim.velocity); break; }
        const double a = (x[i + 1] - 2.0 * x[i] + x[i - 1]) * fs * fs;
        if (std::abs(a) > lim.acceleration) { note(c, i, "acceleration", a, lim.acceleration); break; }
      }
    }
  }
  return first;
}

}  // namespace rigdrive::control
