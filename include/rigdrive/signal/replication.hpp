#pragma once
// How well an achieved response replicates its desired one, channel by channel, in the figures
// a durability engineer signs off on: RMS and peak ratios, the paper's m_i, correlation,
// pseudo-damage ratios and level crossings. Records must already be aligned and of one length.

#include "rigdrive/signal/rainflow.hpp"

#include <Eigen/Core>

#include <vector>

namespace rigdrive::signal {

struct ReplicationOptions {
  std::vector<double> exponents = {3.0, 5.0, 8.0};  // Basquin exponents of the damage ratios
  // Hysteresis gate as a fraction of each desired channel's range (max - min), applied to the
  // desired and the achieved channel alike.
  double gate_fraction = 0.0;
  RainflowResidue residue = RainflowResidue::HalfCycles;
  Eigen::Index crossing_levels = 21;  // levels spanning the desired channel's range, ends included
};

struct ChannelReplication {
  double rms_desired = 0.0, rms_achieved = 0.0;
  double rms_ratio = 0.0;       // RMS(achieved) / RMS(desired)
  double error_ratio = 0.0;     // m_i = RMS(desired - achieved) / RMS(desired)
  double max_ratio = 0.0;       // max(achieved) / max(desired)
  double min_ratio = 0.0;       // min(achieved) / min(desired)
  double correlation = 0.0;     // Pearson, NaN when either channel is flat
  Eigen::VectorXd damage_ratio; // per exponent, achieved / desired pseudo-damage
  Eigen::VectorXd levels;       // the crossing levels
  Eigen::VectorXd crossings_desired, crossings_achieved;  // up-crossings per level
  double mean_crossings_desired = 0.0, mean_crossings_achieved = 0.0;  // of the desired's mean
};

// One entry per channel. Throws std::invalid_argument on mismatched shapes, empty records or
// bad options.
std::vector<ChannelReplication> compare_replication(const Eigen::Ref<const Eigen::MatrixXd>& desired,
                                                    const Eigen::Ref<const Eigen::MatrixXd>& achieved,
                                                    const ReplicationOptions& options = {});

}  // namespace rigdrive::signal
