#include "rigdrive/campaign/campaign.hpp"

#include "coherence_warning.hpp"

#include "rigdrive/campaign/daemon_rig.hpp"
#include "rigdrive/campaign/fmu_rig.hpp"
#include "rigdrive/campaign/noise_sizing.hpp"
#include "rigdrive/campaign/offline_rig.hpp"
#include "rigdrive/campaign/play_journal.hpp"
#include "rigdrive/campaign/report.hpp"
#include "rigdrive/control/composite_file.hpp"
#include "rigdrive/control/strategies.hpp"
#include "rigdrive/daemon/config_file.hpp"
#include "rigdrive/rig/drive_check.hpp"
#include "rigdrive/limits/clip.hpp"
#include "rigdrive/limits/constrain.hpp"
#include "rigdrive/limits/forward_correction.hpp"
#include "rigdrive/limits/forward_model.hpp"
#include "rigdrive/limits/forward_model_file.hpp"
#include "rigdrive/io/atomic_file.hpp"
#include "rigdrive/io/rpc3.hpp"
#include "rigdrive/rt/clock.hpp"
#include "rigdrive/signal/filter.hpp"
#include "rigdrive/signal/metrics.hpp"
#include "rigdrive/signal/sample_rate.hpp"
#include "rigdrive/sim/sim_config.hpp"
#include "rigdrive/sysid/frf.hpp"
#include "rigdrive/sysid/identify.hpp"
#include "rigdrive/sysid/model_file.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <sstream>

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

namespace {

class Progress {
 public:
  Progress(std::ostream& out, const fs::path& log) : out_(out), log_(log, std::ios::app) {}
  void say(const std::string& s) {
    char stamp[32];
    std::snprintf(stamp, sizeof stamp, "[%7.1f s] ", seconds());
    out_ << stamp << s << "\n" << std::flush;
    log_ << stamp << s << "\n" << std::flush;
  }
  void table(const std::string& s) {
    out_ << s << std::flush;
    log_ << s << std::flush;
  }
  double seconds() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count(); }

 private:
  std::ostream& out_;
  std::ofstream log_;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
};

std::string format(const char* fmt, auto... args) {
  char b[512];
  std::snprintf(b, sizeof b, fmt, args...);
  return b;
}

std::string m_text(const Eigen::VectorXd& m) {
  std::string s;
  for (Eigen::Index i = 0; i < m.size(); ++i) s += format("%s%.4f", i ? " " : "", m[i]);
  return s;
}

io::Rpc3WriteOptions file_options(io::Rpc3TimeType type) {
  io::Rpc3WriteOptions o;
  o.floating_point = true;  // exact: these are the campaign's results, not files for a 16-bit controller
  o.time_type = type;
  return o;
}

// The desired response at the rig's rate with the rig's response channels, or a clear refusal.
signal::TimeHistory load_target(const TargetStep& t, control::Rig& rig, Progress& p) {
  signal::TimeHistory target = io::read_rpc3(t.file.string()).history;
  if (target.channels() != rig.response_channels()) {
    throw std::runtime_error(t.file.string() + ": the target has " + std::to_string(target.channels()) +
                             " channels, the rig records " + std::to_string(rig.response_channels()) +
                             " responses; give a target with one channel per response, in the rig's order");
  }
  if (target.samples() < 2) {
    throw std::runtime_error(t.file.string() + ": the target holds " + std::to_string(target.samples()) +
                             " sample(s); a desired response needs at least 2 to be iterated on");
  }
  if (signal::same_rate(target, rig.sample_rate())) {
    target.set_sample_rate(rig.sample_rate());  // the rig's rate, to the digits of the file's DELTA_T
  } else {
    if (!t.resample) {
      throw std::runtime_error(t.file.string() + ": the target is sampled at " +
                               signal::describe_rates(target, rig.sample_rate(), "the rig's rate") +
                               ", and target.resample = false: resample it, or allow resampling");
    }
    const double from = target.sample_rate();
    target = signal::resample(target, rig.sample_rate());
    p.say(format("target resampled from %g Hz to the rig's %g Hz (Fourier, %lld samples)", from, rig.sample_rate(),
                 static_cast<long long>(target.samples())));
  }
  for (Eigen::Index c = 0; c < target.channels(); ++c) {
    if (!target.channel(c).allFinite()) throw std::runtime_error(t.file.string() + ": channel " + target.info(c).name + " holds NaN or Inf");
  }
  return target;
}

}  // namespace

CampaignOutcome run_campaign(const CampaignSpec& spec, control::Rig& real_rig, std::ostream& out, const CampaignHooks& hooks) {
  const fs::path dir = spec.directory;
  fs::create_directories(dir);
  const auto file = [&](const std::string& name) { return (dir / name).string(); };
  Progress p(out, dir / "progress.log");
  JournaledRig rig(real_rig, dir);
  const int steps = 7;
  p.say(format("campaign '%s' on %s", spec.name.c_str(), rig.describe().c_str()));
  if (rig.journaled() > 0) p.say(format("the journal holds %d plays: they are answered from it, not played again", rig.journaled()));

  // The actuators' limits, when the campaign names them: the noise is sized to them, and every
  // drive is checked before it plays.
  std::optional<rig::RigConfig> limit_rig;
  if (!spec.limits.rig_config.empty()) limit_rig = daemon::load_rig_config(spec.limits.rig_config.string());
  if (!limit_rig) limit_rig = daemon_limits(real_rig);

  // 1-2. The noise drive and its response.
  signal::TimeHistory noise;
  if (!spec.excitation.file.empty()) {
    noise = io::read_rpc3(spec.excitation.file.string()).history;
    if (noise.channels() != rig.drive_channels()) {
      throw std::runtime_error(spec.excitation.file.string() + ": " + std::to_string(noise.channels()) +
                               " channels, the rig has " + std::to_string(rig.drive_channels()) + " actuators");
    }
    if (!signal::same_rate(noise, rig.sample_rate())) {
      throw std::runtime_error(spec.excitation.file.string() + ": sampled at " +
                               signal::describe_rates(noise, rig.sample_rate(), "the rig's rate") +
                               " (a drive is never resampled silently)");
    }
    noise.set_sample_rate(rig.sample_rate());
  } else {
    signal::ExcitationSpec s = spec.excitation.spec;
    s.channels = rig.drive_channels();
    s.sample_rate_hz = rig.sample_rate();
    CampaignNoise sized = campaign_noise(s, spec.excitation, limit_rig);
    noise = std::move(sized.noise);
    if (!sized.note.empty()) p.say(sized.note);
  }
  io::write_rpc3(file("noise.drv"), noise, file_options(io::Rpc3TimeType::Drive));
  p.say(format("step 1/%d excitation: %lld samples x %lld channels, %.0f s", steps, static_cast<long long>(noise.samples()),
               static_cast<long long>(noise.channels()), noise.duration()));
  const auto refusal = [&](const signal::TimeHistory& d) -> std::optional<std::string> {
    if (limit_rig) {
      if (auto r = rig::check_drive(d, *limit_rig)) return r->message();
    }
    if (hooks.check_drive) return hooks.check_drive(d);
    return std::nullopt;
  };
  if (auto why = refusal(noise)) throw control::DriveRefused("the noise drive: " + *why + " (lower excitation.end_level or f_high_hz)");
  rig.label_next("noise");
  const bool noise_replayed = rig.replaying();
  const signal::TimeHistory noise_response = rig.play(noise);
  io::write_rpc3(file("noise.rsp"), noise_response, file_options(io::Rpc3TimeType::Response));
  p.say(format("step 2/%d noise played%s", steps, noise_replayed ? " (from the journal)" : ""));

  // 3. The linear models.
  sysid::IdentifyOptions id;
  id.kmin = spec.identification.kmin;
  id.kmax = spec.identification.kmax;
  id.regularizer = spec.identification.regularizer;
  id.gamma = spec.identification.gamma;
  id.auto_gamma = spec.identification.auto_gamma;
  id.holdout_fraction = spec.identification.holdout;
  const sysid::Identification ident = sysid::identify_inverse_fir(noise, noise_response, id);
  sysid::write_model_file(file("hinv.mat"), ident.model, &ident.fit);
  p.say(format("step 3/%d Hinv identified: k = %d..%d, %s, gamma %g%s; drive MSE train %.4g, held-out %.4g", steps, id.kmin,
               id.kmax, ident.fit.regularizer.c_str(), ident.fit.gamma, ident.fit.gamma_from_gcv ? " (GCV)" : "",
               ident.fit.train_mse.mean(), ident.fit.holdout_mse.size() ? ident.fit.holdout_mse.mean() : 0.0));
  sysid::InverseFir frf_model;
  if (spec.identification.frf) {
    sysid::FrfOptions frf;
    frf.segment_length = spec.identification.frf_segment;
    frf.kmin = -spec.identification.frf_segment / 2;
    frf.kmax = spec.identification.frf_segment / 2 - 1;
    frf_model = sysid::frf_inverse_fir(noise, noise_response, frf);
    sysid::write_model_file(file("hinv_frf.mat"), frf_model);
    p.say(format("        FRF baseline: H1 by Welch (%d-sample segments), SVD-truncated inverse", spec.identification.frf_segment));
  }
  const sysid::FrfEstimate coherence = noise_coherence(noise, noise_response, spec.identification.frf_segment);
  for (const std::string& w : coherence_warnings(coherence, noise_response, spec.iteration.band_low_hz, spec.iteration.band_high_hz)) {
    p.say("        warning: " + w);
  }

  // The forward model H, from the same noise play, when a strategy or the limit policy solves
  // drives through it.
  const auto& strategies = spec.iteration.strategies;
  const bool pc_forward = std::find(strategies.begin(), strategies.end(), "predict-correct-forward") != strategies.end();
  std::optional<limits::ForwardModel> forward;
  limits::DriveSolveOptions forward_solve;
  forward_solve.lambda = spec.forward.lambda;
  forward_solve.difference_order = spec.forward.difference_order;
  // Long records in 30 s windows (5 s look-ahead, seamless: limits/drive_solve.hpp): the banded
  // factor's memory stays that of 35 s whatever the target's length.
  forward_solve.window_s = 30.0;
  if (pc_forward || spec.limits.policy == LimitPolicy::optimize) {
    limits::ForwardOptions fo;
    fo.max_lag = spec.forward.taps.value_or(std::max(20, spec.identification.kmax));
    fo.regularizer = spec.identification.regularizer;
    fo.gamma = spec.forward.gamma.value_or(spec.identification.gamma);
    fo.auto_gamma = spec.forward.auto_gamma || (!spec.forward.gamma && spec.identification.auto_gamma);
    fo.holdout_fraction = spec.identification.holdout;
    const limits::ForwardIdentification fid = limits::identify_forward_fir(noise, noise_response, fo);
    forward = fid.model;
    limits::write_forward_model_file(file("forward.mat"), fid.model, &fid.fit);
    const Eigen::VectorXd& fit_ratio = fid.fit.holdout_error_ratio.size() ? fid.fit.holdout_error_ratio : fid.fit.train_error_ratio;
    p.say(format("        forward model H identified: k = 0..%d, gamma %g%s; response error ratio %s %s", fo.max_lag,
                 fid.fit.gamma, fid.fit.gamma_from_gcv ? " (GCV)" : "", fid.fit.holdout_error_ratio.size() ? "held-out" : "train",
                 m_text(fit_ratio).c_str()));
  }

  // 4. psi_0.
  bool needs_psi = false;
  for (const auto& s : strategies) {
    needs_psi = needs_psi || s == "predict-correct" || s.rfind("observe-adapt", 0) == 0 ||
                (s == "predict-correct-forward" && spec.nonlinear.enabled);
  }
  control::NonlinearOptions nl;
  nl.window = spec.nonlinear.window;
  nl.svr.C = spec.nonlinear.C;
  nl.svr.epsilon = spec.nonlinear.epsilon;
  nl.points_per_record = static_cast<Eigen::Index>(spec.nonlinear.points_per_record);
  nl.max_points = static_cast<Eigen::Index>(spec.nonlinear.max_points);
  nl.residual_focus = spec.nonlinear.residual_focus;
  control::TrainingSet d0(nl);
  control::CompositeInverse composite(ident.model);
  if (needs_psi) {
    d0.add_record(ident.model, noise, noise_response, true);
    composite.set_nonlinear(d0.train([&](const std::string& s) { p.say("        psi_0: " + s); }));
    // Hinv and psi_0 in one file (control/composite_file.hpp): what `rigdrive train` writes, so
    // the campaign's composite model can be shown, retrained or evaluated outside it.
    control::write_composite_file(file("composite.mat"), ident.model, &ident.fit, &*composite.nonlinear());
    p.say(format("step 4/%d psi_0 trained on %lld points (window %s), written with Hinv to composite.mat", steps,
                 static_cast<long long>(d0.size()), nl.window.describe().c_str()));
  } else {
    p.say(format("step 4/%d psi_0 not needed by the strategies", steps));
  }

  // 5. The desired response.
  signal::TimeHistory desired;
  if (spec.target.road) {
    RoadSpec road = *spec.target.road;
    road.sample_rate_hz = rig.sample_rate();
    rig.label_next("target-road");
    desired = rig.play(road_drive(road, rig.drive_channels()));
    p.say(format("step 5/%d desired response: the rig's answer to %.0f s of road with %d bumps and potholes", steps,
                 desired.duration(), road.bumps));
  } else {
    desired = load_target(spec.target, rig, p);
    p.say(format("step 5/%d desired response: %s, %.1f s", steps, spec.target.file.c_str(), desired.duration()));
  }
  io::write_rpc3(file("desired.rsp"), desired, file_options(io::Rpc3TimeType::Response));

  // 6. The iterations.
  control::IterationOptions it;
  it.max_iterations = spec.iteration.max_iterations;
  it.tau = spec.iteration.tau;
  it.damage_exponent = spec.iteration.damage_exponent;
  it.damage_band = spec.iteration.damage_band;
  it.correction_band = {.f_low_hz = spec.iteration.band_low_hz, .f_high_hz = spec.iteration.band_high_hz, .transition_hz = 0.5};
  it.check_drive = refusal;
  it.gain = spec.iteration.gain;
  std::vector<limits::ActuatorLimits> actuator_limits;
  if (limit_rig) actuator_limits = limits::limits_for_drive(noise.channel_infos(), *limit_rig);
  // Drives play as float32 (RPC III to the daemon, and the journal): clip a hair inside the limits
  // so that the rounding cannot put a sample that sits at a limit over it.
  std::vector<limits::ActuatorLimits> clip_limits = actuator_limits;
  for (auto& a : clip_limits) {
    const double shrink = 1.0 - 1e-6;
    a.stroke_min_m = a.hold_position_m + (a.stroke_min_m - a.hold_position_m) * shrink;
    a.stroke_max_m = a.hold_position_m + (a.stroke_max_m - a.hold_position_m) * shrink;
    a.max_velocity_m_s *= shrink;
    a.max_acceleration_m_s2 *= shrink;
  }
  if (spec.limits.policy == LimitPolicy::clip) {
    it.limit_drive = [&](const signal::TimeHistory& d) {
      if (limits::within_limits(rounded_to_float(d), actuator_limits)) return d;
      signal::TimeHistory clipped = rounded_to_float(limits::clip_drive(d, clip_limits));
      p.say("        the drive exceeds the actuators' limits: clipped (limits.policy = \"clip\")");
      return clipped;
    };
  } else if (spec.limits.policy == LimitPolicy::optimize) {
    it.limit_drive = [&](const signal::TimeHistory& d) {
      if (limits::within_limits(rounded_to_float(d), actuator_limits)) return d;
      try {
        // The drive within the limits whose predicted response is nearest the computed drive's.
        limits::ConstrainOptions co;
        co.solve = forward_solve;
        const limits::ConstrainedDrive c = limits::constrain_drive(*forward, forward->apply(d), actuator_limits, co);
        p.say("        the drive exceeds the actuators' limits: replaced by the nearest drive within them (Ipopt, " +
              std::to_string(c.iterations) + " iterations); " + limits::describe(c.use));
        return rounded_to_float(c.drive);
      } catch (const limits::LimitsError& e) {
        throw control::DriveRefused(std::string("no drive within the actuators' limits was found: ") + e.what());
      }
    };
  }
  Eigen::VectorXd weights;
  if (!spec.iteration.weights.empty()) {
    if (static_cast<Eigen::Index>(spec.iteration.weights.size()) != rig.drive_channels()) {
      throw std::runtime_error("iteration.weights: " + std::to_string(spec.iteration.weights.size()) + " weights for " +
                               std::to_string(rig.drive_channels()) + " actuators");
    }
    weights = Eigen::Map<const Eigen::VectorXd>(spec.iteration.weights.data(), static_cast<Eigen::Index>(spec.iteration.weights.size()));
  }
  CampaignOutcome outcome;
  std::ofstream csv(file("iterations.csv"));
  csv << "strategy,iteration,accepted,step";
  for (Eigen::Index c = 0; c < desired.channels(); ++c) csv << ",m_" << desired.info(c).name;
  for (Eigen::Index c = 0; c < desired.channels(); ++c) csv << ",damage_" << desired.info(c).name;
  csv << "\n";
  // Columns of the progress lines and the table wide enough for the longest strategy name.
  int width = 18;
  for (const auto& key : strategies) width = std::max(width, static_cast<int>(key.size()));
  for (const std::string& key : spec.iteration.strategies) {
    std::unique_ptr<control::Strategy> strategy;
    const auto log = [&](const std::string& s) { p.say("        " + key + ": " + s); };
    if (key == "frf-linear") {
      strategy = std::make_unique<control::LinearIteration>([&](const signal::TimeHistory& e) { return frf_model.apply(e); },
                                                            weights, "FRF linear");
    } else if (key == "linear") {
      strategy = std::make_unique<control::LinearIteration>([&](const signal::TimeHistory& e) { return ident.model.apply(e); },
                                                            weights, "linear");
    } else if (key == "predict-correct") {
      strategy = std::make_unique<control::PredictCorrect>(composite, weights);
    } else if (key == "predict-correct-forward") {
      strategy = std::make_unique<control::PredictCorrect>(composite, weights, limits::forward_correction(*forward, desired, forward_solve),
                                                           "predict-correct-forward");
    } else if (key == "observe-adapt") {
      strategy = std::make_unique<control::ObserveAdapt>(composite, d0, log);
    } else {
      strategy = std::make_unique<control::ObserveAdapt>(composite, d0, log, control::AdaptUpdate::model_difference);
    }
    p.say(format("step 6/%d iterating: %s (tau %g, at most %d iterations, %s)", steps, strategy->name().c_str(), it.tau,
                 it.max_iterations, it.gain ? format("gain %g per channel, band and %g s segment", it.gain->initial, it.gain->segment_s).c_str()
                                            : "full steps"));
    rig.label_next(key + "-0");
    bool replayed = rig.replaying();
    StrategyOutcome so;
    so.key = key;
    so.result = control::iterate(rig, *strategy, desired, it, [&](const control::IterationStep& s) {
      p.say(format("        %-*s iteration %2d: m_i = %s  D(b=%g) = %s  (computed in %.1f s)%s%s", width, strategy->name().c_str(),
                   s.iteration, m_text(s.error_ratio).c_str(), it.damage_exponent, m_text(s.damage_ratio).c_str(), s.seconds_computing,
                   s.accepted ? "" : ("  (" + s.note + ")").c_str(), replayed ? "  [journal]" : ""));
      csv << key << "," << s.iteration << "," << (s.accepted ? 1 : 0) << "," << s.step;
      for (Eigen::Index c = 0; c < s.error_ratio.size(); ++c) csv << "," << s.error_ratio[c];
      for (Eigen::Index c = 0; c < s.damage_ratio.size(); ++c) csv << "," << s.damage_ratio[c];
      csv << "\n" << std::flush;
      if (hooks.on_iteration) hooks.on_iteration(key, s);
      rig.label_next(key + "-" + std::to_string(s.iteration + 1));
      replayed = rig.replaying();
    });
    for (const auto& s : so.result.steps) {
      if (s.accepted && s.max_error_ratio() <= it.tau) {
        so.iterations_to_tau = s.iteration;
        break;
      }
    }
    io::write_rpc3(file("drive_" + key + ".drv"), so.result.best_step().drive, file_options(io::Rpc3TimeType::Drive));
    io::write_rpc3(file("response_" + key + ".rsp"), so.result.best_step().response, file_options(io::Rpc3TimeType::Response));
    outcome.strategies.push_back(std::move(so));
  }

  // 7. The table and the report.
  for (const auto& s : outcome.strategies) width = std::max(width, static_cast<int>(s.result.strategy.size()));
  std::string table = format("\nmax m_i per iteration (tau = %g; '*': the drive was rejected, its error grew)\n%5s", it.tau, "iter");
  for (const auto& s : outcome.strategies) table += format(" %*s", width, s.result.strategy.c_str());
  table += "\n";
  for (int i = 0; i <= it.max_iterations; ++i) {
    bool any = false;
    std::string row = format("%5d", i);
    for (const auto& s : outcome.strategies) {
      if (static_cast<std::size_t>(i) < s.result.steps.size()) {
        const auto& st = s.result.steps[static_cast<std::size_t>(i)];
        row += format(" %*.4f%s", width - 1, st.max_error_ratio(), st.accepted ? " " : "*");
        any = true;
      } else {
        row += format(" %*s", width, "");
      }
    }
    if (any) table += row + "\n";
  }
  table += "\n";
  for (const auto& s : outcome.strategies) {
    table += format("%-*s best max m_i %.4f at iteration %d; %s\n", width, s.result.strategy.c_str(), s.result.best_step().max_error_ratio(),
                    s.result.best_step().iteration, s.result.stop_reason.c_str());
  }
  p.table(table);
  ReportInput report{.desired = desired, .linear_model = ident.model, .frf_model = spec.identification.frf ? frf_model : ident.model, .runs = {},
                      .coherence = &coherence};
  for (const auto& s : outcome.strategies) report.runs.push_back({s.result.strategy, &s.result});
  write_report(file("report.html"), report);
  outcome.plays_replayed = rig.replayed();
  outcome.plays_played = rig.played();
  p.say(format("step 7/%d done: %d plays on the rig in this run, %d from the journal; report.html, the drives, responses, "
               "models and iterations.csv are in %s",
               steps, outcome.plays_played, outcome.plays_replayed, dir.c_str()));
  return outcome;
}

}  // namespace rigdrive::campaign
