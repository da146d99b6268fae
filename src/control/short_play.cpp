#include "rigdrive/control/short_play.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace rigdrive::control {

void validate(const StretchWindow& w, Eigen::Index samples) {
  const auto rows = [](Eigen::Index a, Eigen::Index b) { return "[" + std::to_string(a) + ", " + std::to_string(b) + ")"; };
  if (w.last <= w.first) throw std::invalid_argument("short play: empty stretch " + rows(w.first, w.last));
  if (w.first < 0 || w.last > samples) {
    throw std::invalid_argument("short play: stretch " + rows(w.first, w.last) + " outside the record of " + std::to_string(samples) +
                                " samples");
  }
  if (w.ramp < 0) throw std::invalid_argument("short play: negative ramp (" + std::to_string(w.ramp) + " samples)");
  if (w.lead_in < 0) throw std::invalid_argument("short play: negative lead-in (" + std::to_string(w.lead_in) + " samples)");
  if (w.lead_in > w.first) {
    throw std::invalid_argument("short play: lead-in of " + std::to_string(w.lead_in) + " samples longer than the " +
                                std::to_string(w.first) + " samples of room before the stretch " + rows(w.first, w.last));
  }
}

signal::TimeHistory short_play_drive(const signal::TimeHistory& drive, const StretchWindow& w) {
  validate(w, drive.samples());
  const Eigen::Index start = w.lead_in_first(), length = w.last - start;
  Eigen::MatrixXd d(w.ramp + length, drive.channels());
  for (Eigen::Index k = 0; k < w.ramp; ++k) {
    const double s = 0.5 * (1.0 - std::cos(std::numbers::pi * static_cast<double>(k) / static_cast<double>(w.ramp)));
    d.row(k) = s * drive.data().row(start);
  }
  d.bottomRows(length) = drive.data().middleRows(start, length);
  signal::TimeHistory out(drive.channel_infos(), drive.sample_rate(), std::move(d));
  out.set_rate_precision(drive.rate_precision());
  return out;
}

ShortPlay short_play(Rig& rig, const signal::TimeHistory& drive, const StretchWindow& w) {
  const signal::TimeHistory d = short_play_drive(drive, w);
  const signal::TimeHistory y = rig.play(d);
  const Eigen::Index length = d.samples() - w.ramp;
  return {y.segment(w.ramp, length), w.lead_in, d.duration()};
}

}  // namespace rigdrive::control
