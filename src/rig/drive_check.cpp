#include "rigdrive/rig/drive_check.hpp"

#include "rigdrive/can/bus_load.hpp"
#include "rigdrive/signal/sample_rate.hpp"

#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>

namespace rigdrive::rig {

std::string DriveRefusal::message() const {
  std::ostringstream out;
  out << "drive refused: ";
  if (!channel.empty()) out << "channel " << channel << ", ";
  if (sample >= 0) out << "sample " << sample << ", ";
  // To the digits that tell them apart: never "204.8 against 204.8".
  const auto [v, l] = signal::texts_apart(value, limit_value);
  out << "limit " << limit << ": value " << v << " against limit " << l;
  return out.str();
}

std::vector<Eigen::Index> map_drive_channels(const signal::TimeHistory& drive, const RigConfig& rig) {
  std::vector<Eigen::Index> columns;
  bool by_name = true;
  for (const ActuatorConfig& a : rig.actuators) {
    const Eigen::Index c = drive.find_channel(a.name);
    if (c < 0) {
      by_name = false;
      break;
    }
    columns.push_back(c);
  }
  if (by_name) return columns;
  if (drive.channels() == static_cast<Eigen::Index>(rig.actuators.size())) {
    columns.clear();
    for (Eigen::Index c = 0; c < drive.channels(); ++c) columns.push_back(c);
    return columns;
  }
  throw std::invalid_argument("drive has " + std::to_string(drive.channels()) + " channels, the rig " +
                              std::to_string(rig.actuators.size()) +
                              " actuators, and not every actuator name is a drive channel");
}

namespace {

std::optional<DriveRefusal> check_ramp(const ActuatorConfig& a, double from, double to, double seconds,
                                       long long sample, const char* which) {
  // The ramps are raised cosines (daemon/ramp.hpp): peak velocity pi d / (2 T), peak acceleration
  // pi^2 d / (2 T^2) for a distance d over T seconds.
  const double d = std::fabs(to - from);
  if (d == 0.0) return std::nullopt;
  const double v = std::numbers::pi * d / (2.0 * seconds);
  const double acc = std::numbers::pi * std::numbers::pi * d / (2.0 * seconds * seconds);
  if (v > a.max_velocity_m_s) {
    return DriveRefusal{a.name, sample, std::string(which) + " velocity (max_velocity_m_s)", v, a.max_velocity_m_s};
  }
  if (acc > a.max_acceleration_m_s2) {
    return DriveRefusal{a.name, sample, std::string(which) + " acceleration (max_acceleration_m_s2)", acc,
                        a.max_acceleration_m_s2};
  }
  return std::nullopt;
}

}  // namespace

std::optional<DriveRefusal> check_drive(const signal::TimeHistory& drive, const RigConfig& rig) {
  if (drive.samples() < 1) return DriveRefusal{"", -1, "samples", 0.0, 1.0};
  if (!signal::same_rate(drive, rig.sample_rate_hz)) {
    return DriveRefusal{"", -1, "sample_rate_hz (drive rate vs rig rate, Hz)", drive.sample_rate(), rig.sample_rate_hz};
  }
  {
    can::BusLoadConfig bl;
    bl.actuators = static_cast<int>(rig.actuators.size());
    bl.response_channels = static_cast<int>(rig.responses.size());
    bl.sample_rate_hz = rig.sample_rate_hz;
    bl.bit_rate = rig.bit_rate;
    const can::BusLoad load = can::compute_bus_load(bl);
    if (!load.fits()) {
      return DriveRefusal{"", -1, "bus_load (worst-case fraction, " + can::describe(bl, load) + ")",
                          load.worst_fraction, can::max_worst_case_load};
    }
  }
  const std::vector<Eigen::Index> columns = map_drive_channels(drive, rig);
  const double fs = rig.sample_rate_hz;
  const Eigen::Index n = drive.samples();
  for (std::size_t i = 0; i < rig.actuators.size(); ++i) {
    const ActuatorConfig& a = rig.actuators[i];
    const auto x = drive.channel(columns[i]);
    for (Eigen::Index k = 0; k < n; ++k) {
      if (!std::isfinite(x(k))) return DriveRefusal{a.name, k, "finite (NaN or Inf)", x(k), 0.0};
    }
    for (Eigen::Index k = 0; k < n; ++k) {
      if (x(k) > a.stroke_max_m) return DriveRefusal{a.name, k, "stroke_max_m", x(k), a.stroke_max_m};
      if (x(k) < a.stroke_min_m) return DriveRefusal{a.name, k, "stroke_min_m", x(k), a.stroke_min_m};
    }
    for (Eigen::Index k = 1; k < n; ++k) {
      const double v = (x(k) - x(k - 1)) * fs;
      if (std::fabs(v) > a.max_velocity_m_s) return DriveRefusal{a.name, k, "max_velocity_m_s", v, a.max_velocity_m_s};
    }
    for (Eigen::Index k = 1; k + 1 < n; ++k) {
      const double acc = (x(k + 1) - 2.0 * x(k) + x(k - 1)) * fs * fs;
      if (std::fabs(acc) > a.max_acceleration_m_s2) {
        return DriveRefusal{a.name, k, "max_acceleration_m_s2", acc, a.max_acceleration_m_s2};
      }
    }
    if (rig.ramp_in_s > 0.0) {
      if (auto r = check_ramp(a, a.hold_position_m, x(0), rig.ramp_in_s, 0, "ramp-in")) return r;
    } else if (x(0) != a.hold_position_m) {
      return DriveRefusal{a.name, 0, "ramp_in_s = 0 needs the drive to start at hold_position_m", x(0),
                          a.hold_position_m};
    }
    if (auto r = check_ramp(a, x(n - 1), a.hold_position_m, rig.ramp_out_s, n - 1, "ramp-out")) return r;
  }
  return std::nullopt;
}

}  // namespace rigdrive::rig
