#pragma once
// Private to the library: the writer's side of the model files (sysid/model_file,
// limits/forward_model_file, control/composite_file), the variables they all write alike, so the
// three files keep one layout for them. mat5_lookup.hpp is the reader's side.

#include "rigdrive/signal/time_history.hpp"
#include "rigdrive/sysid/mat5.hpp"

#include <Eigen/Core>

#include <string>
#include <vector>

namespace rigdrive::sysid::mat5 {

// An N x 1 double array: a value per channel, as MATLAB's column vector.
Variable column(const std::string& name, const Eigen::VectorXd& values);

// Appends `<side>_names` and `<side>_units` (side "drive" or "response"), one row per channel of
// the model's `count`. The names and units come from `channels` when it describes exactly `count`
// channels; otherwise (a model made by hand, or one that carries no names) the names are
// `<unnamed_prefix>1`, `<unnamed_prefix>2`, ... and the units are empty.
void append_channels(std::vector<Variable>& variables, const std::string& side,
                     const std::vector<signal::ChannelInfo>& channels, Eigen::Index count,
                     const std::string& unnamed_prefix);

}  // namespace rigdrive::sysid::mat5
