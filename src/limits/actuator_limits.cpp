#include "rigdrive/limits/actuator_limits.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>

namespace rigdrive::limits {

namespace {

[[noreturn]] void bad(const std::string& what) { throw std::invalid_argument("limits: " + what); }

std::string label(const ActuatorLimits& a, std::size_t i) {
  return a.name.empty() ? "actuator " + std::to_string(i + 1) : "actuator '" + a.name + "'";
}

std::string num(double v) {
  char s[32];
  std::snprintf(s, sizeof s, "%g", v);
  return s;
}

}  // namespace

std::vector<ActuatorLimits> limits_for_drive(const std::vector<signal::ChannelInfo>& drive_channels,
                                             const rig::RigConfig& rig) {
  std::vector<ActuatorLimits> out;
  bool by_name = !drive_channels.empty();
  for (const signal::ChannelInfo& ch : drive_channels) {
    const auto it = std::find_if(rig.actuators.begin(), rig.actuators.end(),
                                 [&](const rig::ActuatorConfig& a) { return a.name == ch.name; });
    if (it == rig.actuators.end()) {
      by_name = false;
      break;
    }
    out.push_back(*it);
  }
  if (by_name) return out;
  if (drive_channels.size() == rig.actuators.size()) return rig.actuators;
  std::string missing;
  for (const signal::ChannelInfo& ch : drive_channels) {
    const bool found = std::any_of(rig.actuators.begin(), rig.actuators.end(),
                                   [&](const rig::ActuatorConfig& a) { return a.name == ch.name; });
    if (!found) {
      missing = ch.name;
      break;
    }
  }
  bad("the drive has " + std::to_string(drive_channels.size()) + " channels and the rig " +
      std::to_string(rig.actuators.size()) + " actuators, and drive channel '" + missing +
      "' names no actuator of the rig");
}

void validate_limits(const std::vector<ActuatorLimits>& limits, Eigen::Index drives) {
  if (static_cast<Eigen::Index>(limits.size()) != drives) {
    bad(std::to_string(limits.size()) + " actuator limits given for " + std::to_string(drives) + " drive channels");
  }
  for (std::size_t i = 0; i < limits.size(); ++i) {
    const ActuatorLimits& a = limits[i];
    const std::string who = label(a, i);
    if (!std::isfinite(a.stroke_min_m) || !std::isfinite(a.stroke_max_m) || !(a.stroke_min_m < a.stroke_max_m)) {
      bad(who + ": infeasible limits: stroke_min_m (" + num(a.stroke_min_m) + ") must be below stroke_max_m (" +
          num(a.stroke_max_m) + "), both finite; an empty stroke leaves the actuator no room to move");
    }
    if (!(a.hold_position_m >= a.stroke_min_m && a.hold_position_m <= a.stroke_max_m)) {
      bad(who + ": infeasible limits: the hold position " + num(a.hold_position_m) + " lies outside the stroke [" +
          num(a.stroke_min_m) + ", " + num(a.stroke_max_m) + "]; the rig starts every run there, so no drive can meet them");
    }
    if (!(a.max_velocity_m_s > 0.0) || !std::isfinite(a.max_velocity_m_s)) {
      bad(who + ": infeasible limits: max_velocity_m_s must be positive and finite, got " + num(a.max_velocity_m_s));
    }
    if (!(a.max_acceleration_m_s2 > 0.0) || !std::isfinite(a.max_acceleration_m_s2)) {
      bad(who + ": infeasible limits: max_acceleration_m_s2 must be positive and finite, got " +
          num(a.max_acceleration_m_s2));
    }
  }
}

double LimitUse::worst() const { return std::max({stroke, velocity, acceleration}); }

std::vector<LimitUse> limit_use(const signal::TimeHistory& drive, const std::vector<ActuatorLimits>& limits) {
  validate_limits(limits, drive.channels());
  const double fs = drive.sample_rate();
  std::vector<LimitUse> out;
  for (Eigen::Index c = 0; c < drive.channels(); ++c) {
    const ActuatorLimits& a = limits[static_cast<std::size_t>(c)];
    LimitUse u;
    u.actuator = a.name.empty() ? drive.info(c).name : a.name;
    const auto x = drive.channel(c);
    const Eigen::Index n = x.size();
    for (Eigen::Index k = 0; k < n; ++k) {
      const double up = a.stroke_max_m - a.hold_position_m, down = a.hold_position_m - a.stroke_min_m;
      const double dev = x(k) - a.hold_position_m;
      double s = 0.0;
      if (dev > 0.0) s = up > 0.0 ? dev / up : INFINITY;
      if (dev < 0.0) s = down > 0.0 ? -dev / down : INFINITY;
      if (!std::isfinite(x(k))) s = INFINITY;
      if (s > u.stroke || u.stroke_sample < 0) {
        u.stroke = s;
        u.stroke_sample = k;
      }
      if (k >= 1) {
        const double v = std::fabs(x(k) - x(k - 1)) * fs / a.max_velocity_m_s;
        if (v > u.velocity || u.velocity_sample < 0) {
          u.velocity = v;
          u.velocity_sample = k;
        }
      }
      if (k >= 1 && k + 1 < n) {
        const double acc = std::fabs(x(k + 1) - 2.0 * x(k) + x(k - 1)) * fs * fs / a.max_acceleration_m_s2;
        if (acc > u.acceleration || u.acceleration_sample < 0) {
          u.acceleration = acc;
          u.acceleration_sample = k;
        }
      }
    }
    out.push_back(u);
  }
  return out;
}

bool within_limits(const signal::TimeHistory& drive, const std::vector<ActuatorLimits>& limits) {
  validate_limits(limits, drive.channels());
  const double fs = drive.sample_rate();
  for (Eigen::Index c = 0; c < drive.channels(); ++c) {
    const ActuatorLimits& a = limits[static_cast<std::size_t>(c)];
    const auto x = drive.channel(c);
    const Eigen::Index n = x.size();
    // The same expressions as rig::check_drive, so "within" here means "passes" there.
    for (Eigen::Index k = 0; k < n; ++k) {
      if (!std::isfinite(x(k)) || x(k) > a.stroke_max_m || x(k) < a.stroke_min_m) return false;
      if (k >= 1 && std::fabs((x(k) - x(k - 1)) * fs) > a.max_velocity_m_s) return false;
      if (k >= 1 && k + 1 < n && std::fabs((x(k + 1) - 2.0 * x(k) + x(k - 1)) * fs * fs) > a.max_acceleration_m_s2) {
        return false;
      }
    }
  }
  return true;
}

std::string describe(const std::vector<LimitUse>& use) {
  std::ostringstream out;
  char line[256];
  for (const LimitUse& u : use) {
    std::snprintf(line, sizeof line, "%s: stroke %.0f %% (sample %ld), velocity %.0f %% (sample %ld), acceleration %.0f %% (sample %ld)\n",
                  u.actuator.c_str(), 100.0 * u.stroke, static_cast<long>(u.stroke_sample), 100.0 * u.velocity,
                  static_cast<long>(u.velocity_sample), 100.0 * u.acceleration, static_cast<long>(u.acceleration_sample));
    out << line;
  }
  return out.str();
}

}  // namespace rigdrive::limits
