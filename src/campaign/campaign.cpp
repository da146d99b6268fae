#include "rigdrive/campaign/campaign.hpp"

#include "campaign_steps.hpp"
#include "short_play_rig.hpp"

#include "rigdrive/campaign/daemon_rig.hpp"
#include "rigdrive/campaign/fmu_rig.hpp"
#include "rigdrive/campaign/offline_rig.hpp"
#include "rigdrive/campaign/play_journal.hpp"
#include "rigdrive/io/atomic_file.hpp"
#include "rigdrive/rt/clock.hpp"
#include "rigdrive/sim/sim_config.hpp"

#include <algorithm>
#include <ctime>
#include <stdexcept>

namespace rigdrive::campaign {

namespace fs = std::filesystem;

std::unique_ptr<control::Rig> make_rig(const RigSpec& spec) {
  if (spec.kind == RigKind::daemon) return std::make_unique<DaemonRig>(spec.socket);
  if (spec.kind == RigKind::fmu) return std::make_unique<FmuRig>(spec.fmu, spec.fmu_setup, spec.fmu_names_drive, spec.fmu_names_target);
  sim::SimConfig config;
  if (!spec.sim_config.empty()) config = sim::load_sim_config(spec.sim_config.string());
  return std::make_unique<OfflineRig>(sim::make_plant(config, spec.sim_config.empty() ? spec.plant : ""));
}

std::string prepare_campaign_directory(const CampaignSpec& spec, bool restart) {
  const fs::path dir = spec.directory;
  fs::create_directories(dir);
  const fs::path copy = dir / "campaign.toml";
  const bool has_journal = !read_journal(dir).empty();
  std::string kept;
  if (fs::exists(copy)) kept = io::read_file_bytes(copy.string());
  const bool same = kept == spec.source_text;
  std::string said;
  if (has_journal && (!same || restart)) {
    if (!restart) {
      throw std::runtime_error("campaign directory " + dir.string() + " holds the plays of a different campaign file (" +
                               copy.string() + "): run it with that file to resume, or add --restart to start over " +
                               "(the old plays are moved to " + (dir / "superseded-<time>").string() + ", not deleted)");
    }
    const std::string stamp = rt::utc_stamp(std::time(nullptr));
    fs::path aside = dir / ("superseded-" + stamp);
    for (int n = 2; fs::exists(aside); ++n) aside = dir / ("superseded-" + stamp + "-" + std::to_string(n));
    fs::create_directories(aside);
    for (const char* name : {"journal.tsv", "plays", "campaign.toml"}) {
      if (fs::exists(dir / name)) fs::rename(dir / name, aside / name);
    }
    said = "restarting: the previous plays were moved to " + aside.string();
  } else if (has_journal) {
    said = "resuming the campaign in " + dir.string() + " from its journal";
  } else {
    said = "starting the campaign in " + dir.string();
  }
  if (!spec.source_text.empty() && (!same || !fs::exists(copy))) {
    const std::string& t = spec.source_text;
    io::write_file_atomically(copy.string(), std::span(reinterpret_cast<const std::uint8_t*>(t.data()), t.size()));
  }
  return said;
}

CampaignOutcome run_campaign(const CampaignSpec& spec, control::Rig& real_rig, std::ostream& out, const CampaignHooks& hooks) {
  fs::create_directories(spec.directory);
  Progress p(out, spec.directory / "progress.log");
  JournaledRig rig(real_rig, spec.directory);
  CampaignRun run{spec, rig, p};
  p.say(format("campaign '%s' on %s", spec.name.c_str(), rig.describe().c_str()));
  if (rig.journaled() > 0) p.say(format("the journal holds %d plays: they are answered from it, not played again", rig.journaled()));

  // The actuators' limits when known: the noise is sized to them, and every drive is checked
  // (and, by the policy, solved or clipped) before it plays.
  const DriveLimits limits(spec.limits, real_rig, hooks);
  std::vector<const StrategyKind*> kinds;
  bool needs_psi = false, needs_forward = limits.solves();
  for (const std::string& key : spec.iteration.strategies) {
    kinds.push_back(&strategy_kind(key));
    needs_psi = needs_psi || kinds.back()->psi == PsiUse::required || (kinds.back()->psi == PsiUse::if_enabled && spec.nonlinear.enabled);
    needs_forward = needs_forward || kinds.back()->needs_forward;
  }

  const NoiseRun noise = play_noise(run, limits);
  const Models models = identify(run, noise, needs_forward);
  const Psi psi = train_psi(run, models, noise, needs_psi);
  const signal::TimeHistory desired = make_target(run);

  const control::IterationOptions it = iteration_options(run, limits, noise, models);
  Eigen::VectorXd weights;
  if (!spec.iteration.weights.empty()) {
    if (static_cast<Eigen::Index>(spec.iteration.weights.size()) != rig.drive_channels()) {
      throw std::runtime_error("iteration.weights: " + std::to_string(spec.iteration.weights.size()) + " weights for " +
                               std::to_string(rig.drive_channels()) + " actuators");
    }
    weights = Eigen::Map<const Eigen::VectorXd>(spec.iteration.weights.data(), static_cast<Eigen::Index>(spec.iteration.weights.size()));
  }
  IterationCsv csv(run.file("iterations.csv"), desired);
  ShortPlayRig short_rig(rig, [&limits](const signal::TimeHistory& d) { return limits.refusal(d); });
  // The progress lines' strategy column, wide enough for the longest name.
  int width = 18;
  for (const auto* k : kinds) width = std::max(width, static_cast<int>(k->key.size()));
  CampaignOutcome outcome;
  for (const StrategyKind* kind : kinds) {
    const StrategyInputs inputs{.linear = models.hinv.model, .frf = models.frf, .composite = psi.composite, .d0 = psi.d0,
                                .forward = models.forward, .forward_solve = models.forward_solve, .desired = desired,
                                .weights = weights, .log = [&p, key = kind->key](const std::string& s) { p.say("        " + key + ": " + s); },
                                .band = it.correction_band, .frequency_wls = spec.frequency_wls, .short_rig = &short_rig,
                                .stretch_newton = spec.stretch_newton};
    outcome.strategies.push_back(run_strategy(run, *kind, inputs, it, limits, csv, hooks, width));
  }

  report(run, models, desired, outcome, it);
  outcome.plays_replayed = rig.replayed();
  outcome.plays_played = rig.played();
  p.say(format("step 7/%d done: %d plays on the rig in this run, %d from the journal; report.html, the drives, responses, "
               "models and iterations.csv are in %s",
               campaign_steps, outcome.plays_played, outcome.plays_replayed, spec.directory.c_str()));
  return outcome;
}

}  // namespace rigdrive::campaign
