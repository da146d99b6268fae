// Steps 6 and 7 of a campaign (campaign_steps.hpp): each strategy's iterations, and the report.
#include "campaign_steps.hpp"

#include "rigdrive/io/rpc3.hpp"

namespace rigdrive::campaign {

control::IterationOptions iteration_options(CampaignRun& run, const DriveLimits& limits, const NoiseRun& noise,
                                            const Models& models) {
  const campaign::IterationStep& spec = run.spec.iteration;  // the [iteration] table
  control::IterationOptions it;
  it.max_iterations = spec.max_iterations;
  it.tau = spec.tau;
  it.damage_exponent = spec.damage_exponent;
  it.damage_band = spec.damage_band;
  it.correction_band = {.f_low_hz = spec.band_low_hz, .f_high_hz = spec.band_high_hz, .transition_hz = 0.5};
  it.check_drive = [&limits](const signal::TimeHistory& d) { return limits.refusal(d); };
  it.limit_drive = limits.policy(noise.drive.channel_infos(), models.forward ? &*models.forward : nullptr, models.forward_solve,
                                 run.progress);
  it.gain = spec.gain;
  // A strategy that cannot go on stops at its best drive; the next one still runs.
  it.stop_when_refused = true;
  return it;
}

StrategyOutcome run_strategy(CampaignRun& run, const StrategyKind& kind, const StrategyInputs& inputs,
                             const control::IterationOptions& it, const DriveLimits& limits, IterationCsv& csv,
                             const CampaignHooks& hooks, int width) {
  Progress& p = run.progress;
  JournaledRig& rig = run.rig;
  const std::string& key = kind.key;
  const std::unique_ptr<control::Strategy> strategy = kind.make(inputs);
  p.say(format("step 6/%d iterating: %s (tau %g, at most %d iterations, %s; %s)", campaign_steps, strategy->name().c_str(), it.tau,
               it.max_iterations,
               it.gain ? format("gain %g per channel, band and %g s segment", it.gain->initial, it.gain->segment_s).c_str() : "full steps",
               limits.describe().c_str()));
  rig.label_next(key + "-0");
  StrategyOutcome so;
  so.key = key;
  try {
    so.result = control::iterate(rig, *strategy, inputs.desired, it, [&](const control::IterationStep& s) {
      // The full play is the last play before this line; the strategy's short plays came before it.
      const std::string shorts =
          s.short_plays.plays > 0 ? format(", %d short plays, %.0f s of rig time", s.short_plays.plays, s.short_plays.seconds) : "";
      p.say(format("        %-*s iteration %2d: m_i = %s  D(b=%g) = %s  (computed in %.1f s%s)%s%s", width, strategy->name().c_str(),
                   s.iteration, m_text(s.error_ratio).c_str(), it.damage_exponent, m_text(s.damage_ratio).c_str(), s.seconds_computing,
                   shorts.c_str(), s.accepted ? "" : ("  (" + s.note + ")").c_str(), rig.last_replayed() ? "  [journal]" : ""));
      csv.add(key, s);
      if (hooks.on_iteration) hooks.on_iteration(key, s);
      rig.label_next(key + "-" + std::to_string(s.iteration + 1));
    });
  } catch (const control::DriveRefused& e) {
    // The first drive: there is no drive to stop at.
    so.result.strategy = strategy->name();
    so.result.refusal = e.what();
    so.result.stop_reason = std::string("no drive could play: ") + e.what();
  }
  if (!so.result.refusal.empty()) {
    p.say("        " + strategy->name() + " stopped: " + so.result.stop_reason + "; the campaign goes on");
  }
  if (so.result.steps.empty()) return so;
  for (const auto& s : so.result.steps) {
    if (s.accepted && s.max_error_ratio() <= it.tau) {
      so.iterations_to_tau = s.iteration;
      break;
    }
  }
  io::write_rpc3(run.file("drive_" + key + ".drv"), so.result.best_step().drive, artifact_options(io::Rpc3TimeType::Drive));
  io::write_rpc3(run.file("response_" + key + ".rsp"), so.result.best_step().response, artifact_options(io::Rpc3TimeType::Response));
  return so;
}

void report(CampaignRun& run, const Models& models, const signal::TimeHistory& desired, const CampaignOutcome& outcome,
            const control::IterationOptions& it) {
  ReportInput in{.desired = desired, .linear_model = models.hinv.model, .frf_model = models.frf, .runs = {},
                 .coherence = &models.coherence};
  for (const auto& s : outcome.strategies) in.runs.push_back({s.result.strategy, &s.result});
  run.progress.table(iteration_table(in.runs, it.tau, it.max_iterations));
  write_report(run.file("report.html"), in);
}

}  // namespace rigdrive::campaign
