#pragma once
// Level-crossing counts (ASTM E1049-85 5.1) and range histograms: the spectra a durability
// engineer lays desired beside achieved. Both are taken from the turning points, so a hysteresis
// gate applies to them as it does to the rainflow count.

#include "rigdrive/signal/rainflow.hpp"

#include <Eigen/Core>

#include <vector>

namespace rigdrive::signal {

// `count` levels evenly spaced from lo to hi inclusive (count >= 1; one level is lo).
Eigen::VectorXd crossing_levels(double lo, double hi, Eigen::Index count);

// Per level L, how often the signal crosses it going up: a rise from a valley v to a peak p
// with v < L <= p counts once (the standard's positive-slope count; a signal that returns below
// a level crosses it going down as often, give or take one).
Eigen::VectorXd level_crossings(const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>& levels,
                                double gate = 0.0);
Eigen::VectorXd level_crossings(const std::vector<double>& turning_points, const Eigen::Ref<const Eigen::VectorXd>& levels);

struct RangeHistogram {
  Eigen::VectorXd edges;   // bins + 1 ascending edges; bin i holds edges[i] <= range < edges[i+1]
  Eigen::VectorXd counts;  // cycles per bin, half cycles as 0.5; the last bin also holds its upper edge
};

// Cycles binned by range. Ranges outside [edges.front(), edges.back()] are not counted.
// Throws on fewer than two edges or edges that do not ascend.
RangeHistogram range_histogram(const std::vector<RainflowCycle>& cycles, const Eigen::Ref<const Eigen::VectorXd>& edges);

}  // namespace rigdrive::signal
