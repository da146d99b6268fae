#pragma once
// Pseudo-damage: Miner's sum over the rainflow cycles with a Basquin S-N curve N = C S^-b,
// D = sum n_i S_i^b (S the cycle's range, C left out). The absolute value means nothing without
// the part's S-N curve; the ratio of the achieved to the desired damage per channel is what a
// durability engineer signs a drive off on (1 = the rig does the proving ground's damage). Steel
// welds sit near b = 3, parts near b = 5, high-cycle fatigue near b = 8: hence the default list.

#include "rigdrive/signal/rainflow.hpp"

#include <Eigen/Core>

#include <string>
#include <vector>

namespace rigdrive::signal {

// The exponents reported unless asked otherwise: 3, 5, 8.
std::vector<double> default_damage_exponents();

// One value per exponent. Throws on a non-positive or non-finite exponent.
Eigen::VectorXd pseudo_damage(const std::vector<RainflowCycle>& cycles, const std::vector<double>& exponents);

// exponents x channels: the pseudo-damage of every column.
Eigen::MatrixXd pseudo_damage(const Eigen::Ref<const Eigen::MatrixXd>& samples_by_channel,
                              const std::vector<double>& exponents, const RainflowOptions& options = {});

// exponents x channels: achieved damage / desired damage. The gate, if any, is the same for
// both (it is the desired signal's noise floor that sets it). Shapes need not match in length;
// channel counts must. A desired channel without cycles gives +inf where the achieved one has
// some, 1 where it has none either.
Eigen::MatrixXd damage_ratio(const Eigen::Ref<const Eigen::MatrixXd>& desired,
                             const Eigen::Ref<const Eigen::MatrixXd>& achieved,
                             const std::vector<double>& exponents, const RainflowOptions& options = {});

// Parses "3,5,8" into exponents; throws std::invalid_argument naming the bad item.
std::vector<double> parse_damage_exponents(const std::string& list);

}  // namespace rigdrive::signal
