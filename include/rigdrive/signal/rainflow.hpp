#pragma once
// Rainflow cycle counting per ASTM E1049-85 (reapproved 2017), section 5.4.4: the count a
// durability test is signed off on. A load history is reduced to its peaks and valleys (turning
// points), then the three-point method pairs ranges into full cycles; what is left (the residue)
// is counted as half cycles, as the standard does, or, for a drive that the rig plays over and
// over, closed into full cycles by counting the history as if it repeated (the standard's note
// on repeated histories: start and end at the largest peak).

#include <Eigen/Core>

#include <vector>

namespace rigdrive::signal {

struct RainflowCycle {
  double range = 0.0;  // |peak - valley|, in the channel's unit
  double mean = 0.0;   // (peak + valley) / 2
  double count = 0.0;  // 1 for a full cycle, 0.5 for a half cycle
};

enum class RainflowResidue {
  HalfCycles,  // ASTM E1049-85 5.4.4 as written: every range not closed counts 0.5
  Repeated,    // the history is played again and again: every cycle closes, counts are whole
};

struct RainflowOptions {
  // Hysteresis gate in the channel's unit: a reversal smaller than the gate is no reversal, so
  // noise on a slow signal does not add small cycles. 0 keeps every reversal.
  double gate = 0.0;
  RainflowResidue residue = RainflowResidue::HalfCycles;
};

// The peaks and valleys of x: the first and last samples, and every sample where the signal
// turns by more than `gate` (flat stretches count once). Throws on a negative or non-finite gate
// or a non-finite sample (naming the sample).
std::vector<double> turning_points(const Eigen::Ref<const Eigen::VectorXd>& x, double gate = 0.0);

// The cycles of x, in the order the standard counts them (not merged: equal ranges appear as
// often as they are counted). Fewer than two turning points give no cycles.
std::vector<RainflowCycle> rainflow(const Eigen::Ref<const Eigen::VectorXd>& x, const RainflowOptions& options = {});

// The same on turning points already extracted (alternating peaks and valleys).
std::vector<RainflowCycle> rainflow_turning_points(const std::vector<double>& points, RainflowResidue residue);

// Total cycle count (half cycles as 0.5).
double cycle_count(const std::vector<RainflowCycle>& cycles);

}  // namespace rigdrive::signal
