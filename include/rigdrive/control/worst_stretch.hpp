#pragma once
// Where in a record the error lives: the stretch that holds the most of it, found from the
// desired and the achieved response alone, as a rig can. On a rough road the error a linear
// correction leaves gathers around a few events (a tire's flight, a bump stop); a stretch pass
// (stretch_newton.hpp) works on the worst of them.

#include "rigdrive/signal/time_history.hpp"

#include <Eigen/Core>

#include <vector>

namespace rigdrive::control {

struct ErrorStretch {
  Eigen::Index first = 0, last = 0;  // samples [first, last)
  double share = 0;                  // of the record's error energy, on the stretch
};

// The per-sample error energy (each channel's error over its desired rms, squared, summed over
// channels) averaged over `smooth_s`, its peak, and from there back and forth to where that
// average falls below `share` of the peak. Throws std::invalid_argument for mismatched records,
// smooth_s <= 0 or share outside (0, 1).
ErrorStretch worst_stretch(const signal::TimeHistory& desired, const signal::TimeHistory& response, double smooth_s, double share);

// Up to `count` disjoint stretches, in time order: each next one found as worst_stretch finds the
// first, from the highest peak outside the stretches found so far widened by `gap_s` either side
// (so that one stretch's lead-in and settling do not run into another's). Where the error is
// spread over a record, one stretch holds a tenth of it. Throws as worst_stretch, and for
// count < 1 or gap_s < 0.
std::vector<ErrorStretch> worst_stretches(const signal::TimeHistory& desired, const signal::TimeHistory& response, double smooth_s,
                                          double share, int count, double gap_s);

}  // namespace rigdrive::control
