#include "rigdrive/limits/clip.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace rigdrive::limits {

namespace {

// The largest per-sample velocity u toward an end `distance` away that decelerating by `accel`
// per sample can still stop before it: u + u^2 / (2 accel) <= distance bounds the distance the
// braking covers (u + (u - a) + (u - 2a) + ... <= u + u^2 / 2a), and the bound carries over from
// each sample to the next, so braking is always possible once it holds.
double stoppable_step(double distance, double accel) {
  if (distance <= 0.0) return 0.0;
  return accel * (std::sqrt(1.0 + 2.0 * distance / accel) - 1.0);
}

}  // namespace

signal::TimeHistory clip_drive(const signal::TimeHistory& drive, const std::vector<ActuatorLimits>& limits) {
  validate_limits(limits, drive.channels());
  const double fs = drive.sample_rate();
  // A hair inside each limit, so the rounding of (x(k) - x(k-1)) fs cannot land on the wrong side.
  const double keep = 1.0 - 1e-9;
  signal::TimeHistory out = drive;
  for (Eigen::Index c = 0; c < drive.channels(); ++c) {
    const ActuatorLimits& a = limits[static_cast<std::size_t>(c)];
    const double step = a.max_velocity_m_s / fs * keep, curve = a.max_acceleration_m_s2 / (fs * fs) * keep;
    const double lo_stroke = a.stroke_min_m, hi_stroke = a.stroke_max_m;
    const auto x = drive.channel(c);
    auto y = out.channel(c);
    for (Eigen::Index k = 0; k < x.size(); ++k) {
      if (!std::isfinite(x(k))) {
        throw std::invalid_argument("limits: drive channel '" + drive.info(c).name + "' has NaN or Inf at sample " +
                                    std::to_string(k));
      }
      if (k == 0) {
        y(0) = std::clamp(x(0), lo_stroke, hi_stroke);
        continue;
      }
      const double prev = y(k - 1);
      double lo = std::max(lo_stroke, prev - step), hi = std::min(hi_stroke, prev + step);
      if (k >= 2) {
        const double coast = 2.0 * prev - y(k - 2);
        lo = std::max(lo, coast - curve);
        hi = std::min(hi, coast + curve);
      }
      hi = std::min(hi, prev + stoppable_step(hi_stroke - prev, curve));
      lo = std::max(lo, prev - stoppable_step(prev - lo_stroke, curve));
      y(k) = lo <= hi ? std::clamp(x(k), lo, hi) : 0.5 * (lo + hi);
    }
  }
  return out;
}

}  // namespace rigdrive::limits
