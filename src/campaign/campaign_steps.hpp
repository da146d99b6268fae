#pragma once
// The steps of a campaign (campaign.hpp), each a function from what the steps before it made to
// what it makes, so that run_campaign reads as the list of them:
//   play_noise      1-2  the noise drive and its response
//   identify        3    Hinv, the FRF baseline, the noise run's coherence, the forward model H
//   train_psi       4    psi_0 on Hinv's residuals, when a strategy uses it
//   make_target     5    the desired response at the rig's rate
//   run_strategy    6    one strategy's iterations, its best drive and response written
//   report          7    the m_i table and report.html

#include "drive_limits.hpp"
#include "progress.hpp"
#include "strategy_table.hpp"

#include "rigdrive/campaign/campaign.hpp"
#include "rigdrive/campaign/play_journal.hpp"
#include "rigdrive/campaign/report.hpp"
#include "rigdrive/control/composite.hpp"
#include "rigdrive/io/rpc3.hpp"
#include "rigdrive/limits/drive_solve.hpp"
#include "rigdrive/limits/forward_model.hpp"
#include "rigdrive/sysid/frf.hpp"
#include "rigdrive/sysid/identify.hpp"

#include <optional>
#include <string>

namespace rigdrive::campaign {

inline constexpr int campaign_steps = 7;

// What every step works in: the campaign, its rig (journaled), its progress lines, its directory.
struct CampaignRun {
  const CampaignSpec& spec;
  JournaledRig& rig;
  Progress& progress;
  std::string file(const std::string& name) const { return (spec.directory / name).string(); }
};

// The campaign's drive and response files: exact floats, for they are its results, not files for
// a 16-bit controller.
inline io::Rpc3WriteOptions artifact_options(io::Rpc3TimeType type) {
  io::Rpc3WriteOptions o;
  o.floating_point = true;
  o.time_type = type;
  return o;
}

struct NoiseRun {
  signal::TimeHistory drive;
  signal::TimeHistory response;
};
// Refuses a noise drive beyond `limits` before it plays (there is no campaign without it).
NoiseRun play_noise(CampaignRun& run, const DriveLimits& limits);

struct Models {
  sysid::Identification hinv;
  sysid::InverseFir frf;  // the FRF baseline; Hinv's shape without identification.frf
  sysid::FrfEstimate coherence;
  std::optional<limits::ForwardModel> forward;  // when `with_forward`
  limits::DriveSolveOptions forward_solve;      // the drive solve through it ([forward])
};
Models identify(CampaignRun& run, const NoiseRun& noise, bool with_forward);

struct Psi {
  control::TrainingSet d0;
  control::CompositeInverse composite;  // Hinv, with psi_0 when trained
};
Psi train_psi(CampaignRun& run, const Models& models, const NoiseRun& noise, bool needed);

signal::TimeHistory make_target(CampaignRun& run);

// The iteration options the spec gives, with `limits`' check and policy for drives like `noise`.
control::IterationOptions iteration_options(CampaignRun& run, const DriveLimits& limits, const NoiseRun& noise,
                                            const Models& models);

// One strategy iterated to its end. A strategy that cannot go on (a drive refused, no drive
// within the limits) stops at its best drive, saying why; the campaign goes on.
// `width`: the strategy names' column in the progress lines.
StrategyOutcome run_strategy(CampaignRun& run, const StrategyKind& kind, const StrategyInputs& inputs,
                             const control::IterationOptions& options, const DriveLimits& limits, IterationCsv& csv,
                             const CampaignHooks& hooks, int width);

void report(CampaignRun& run, const Models& models, const signal::TimeHistory& desired, const CampaignOutcome& outcome,
            const control::IterationOptions& options);

}  // namespace rigdrive::campaign
