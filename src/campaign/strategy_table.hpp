#pragma once
// The strategies a campaign file may name, each with what it needs and how it is made: one table,
// read by the campaign file's reader (the names it accepts, what each needs) and by the campaign
// (the strategy it makes), so that a name the reader takes always makes its own strategy.

#include "rigdrive/control/composite.hpp"
#include "rigdrive/control/frequency_wls.hpp"
#include "rigdrive/control/iteration.hpp"
#include "rigdrive/control/rig.hpp"
#include "rigdrive/control/strategies.hpp"
#include "rigdrive/control/stretch_newton.hpp"
#include "rigdrive/limits/drive_solve.hpp"
#include "rigdrive/limits/forward_model.hpp"
#include "rigdrive/signal/filter.hpp"
#include "rigdrive/sysid/inverse_fir.hpp"

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace rigdrive::campaign {

// What a strategy is made from: the campaign's models once identified and trained.
struct StrategyInputs {
  const sysid::InverseFir& linear;  // Hinv
  const sysid::InverseFir& frf;     // the FRF baseline (identification.frf = true)
  const control::CompositeInverse& composite;  // Hinv with psi_0 when trained
  const control::TrainingSet& d0;              // psi_0's training set
  const std::optional<limits::ForwardModel>& forward;
  const limits::DriveSolveOptions& forward_solve;
  const signal::TimeHistory& desired;
  const Eigen::VectorXd& weights;  // per drive channel; empty: 1
  control::Log log;                // the strategy's own lines for the progress log
  signal::BandPass band = {.f_low_hz = 0.5, .f_high_hz = 50.0};  // [iteration]'s correction band
  control::FrequencyWlsOptions frequency_wls = {};  // [frequency_wls]; its band is `band`
  // Where a strategy's own short plays go (stretch-newton's): the campaign's rig, journaled and
  // checked as every play is. nullptr: such a strategy cannot be made.
  control::Rig* short_rig = nullptr;
  control::StretchNewtonOptions stretch_newton = {};  // [stretch_newton]; its tau is [iteration]'s
};

// When psi_0 is trained for a strategy.
enum class PsiUse {
  none,        // never
  required,    // always: the strategy is psi (nonlinear.enabled must be true)
  if_enabled,  // when nonlinear.enabled
};

struct StrategyKind {
  std::string key;        // the name in [iteration] strategies
  bool needs_frf = false;      // the FRF baseline (identification.frf = true)
  PsiUse psi = PsiUse::none;
  bool needs_forward = false;  // the forward model H
  std::function<std::unique_ptr<control::Strategy>(const StrategyInputs&)> make;
};

const std::vector<StrategyKind>& strategy_table();

// The entry of `key`; throws std::invalid_argument naming the known keys.
const StrategyKind& strategy_kind(const std::string& key);

}  // namespace rigdrive::campaign
