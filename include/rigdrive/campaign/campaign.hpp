#pragma once
// A campaign from its file to the final drives (`rigdrive campaign run CAMPAIGN.toml`):
//   1. the noise drive (generated or given), 2. its play, 3. the inverse FIR Hinv (and the FRF
//   baseline), 4. psi_0 on the residuals of Hinv, 5. the desired response, 6. the iterations of
//   each strategy, 7. the final drives, the m_i table and the report (the steps:
//   src/campaign/campaign_steps.hpp). With the actuators' limits known, a drive beyond them is
//   made to fit by [limits] policy (default: solved within them); a strategy whose drive still
//   cannot play stops at its best drive, the reason in its stop_reason, the table and the
//   report, and the next strategy runs.
// Every artifact goes to the campaign directory:
//   campaign.toml          the campaign file it was run with
//   journal.tsv, plays/    every play, drive and response (play_journal.hpp: resume by replay)
//   noise.drv, noise.rsp   the identification record
//   hinv.mat, hinv_frf.mat the linear models (sysid/model_file.hpp; scipy.io.loadmat opens them)
//   composite.mat          Hinv with psi_0, when a strategy uses psi (control/composite_file.hpp)
//   forward.mat            the forward FIR H, when predict-correct-forward or limits.policy =
//                          "optimize" (with the limits known) uses it (limits/forward_model_file.hpp)
//   desired.rsp            the target at the rig's rate
//   drive_<strategy>.drv, response_<strategy>.rsp   each strategy's best drive and its response
//   iterations.csv         m_i and the damage ratio per channel, iteration and strategy
//   report.html            impulse responses, convergence, desired vs achieved
//   progress.log           the progress lines, as printed

#include "rigdrive/campaign/campaign_spec.hpp"
#include "rigdrive/control/iteration.hpp"
#include "rigdrive/control/rig.hpp"

#include <functional>
#include <memory>
#include <ostream>

namespace rigdrive::campaign {

// The rig a spec names: an OfflineRig over the sim plant, a DaemonRig, or an FmuRig.
std::unique_ptr<control::Rig> make_rig(const RigSpec& spec);

// Makes the campaign directory ready. A directory started from another campaign file is
// refused, unless `restart`; `restart` moves the old journal and plays to superseded-<time>/ (a
// rig's plays are never deleted) and starts over. Returns what it did, for the progress log.
std::string prepare_campaign_directory(const CampaignSpec& spec, bool restart);

struct StrategyOutcome {
  std::string key;
  // result.refusal: why the strategy stopped early (a refused drive, no drive within the
  // limits); no steps when even its first drive could not play.
  control::IterationResult result;
  int iterations_to_tau = -1;  // first accepted iteration with every m_i <= tau, or -1
};

struct CampaignOutcome {
  std::vector<StrategyOutcome> strategies;
  int plays_replayed = 0;  // answered from the journal
  int plays_played = 0;    // played on the rig in this run
};

struct CampaignHooks {
  // After every iteration of every strategy (LCM publication, live displays).
  std::function<void(const std::string& strategy_key, const control::IterationStep&)> on_iteration;
  // The pre-play check of every iteration drive (the daemon's limits on a real rig).
  std::function<std::optional<std::string>(const signal::TimeHistory&)> check_drive;
};

// Runs (or resumes) the campaign in spec.directory on `rig`, printing progress and the m_i
// tables to `out`. Throws on bad input (a target with the wrong channels, a journal that does
// not match) and on a noise drive the rig refuses, with what is wrong and where; whatever was
// played is kept.
CampaignOutcome run_campaign(const CampaignSpec& spec, control::Rig& rig, std::ostream& out,
                             const CampaignHooks& hooks = {});

}  // namespace rigdrive::campaign
