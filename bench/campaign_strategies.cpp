// The strategies measured on the default nonlinear trailer, from the same identification data:
// for the FRF baseline, time-domain linear iteration, predict-correct (its correction through Hinv,
// and through the forward-model drive solve: pcf), observe-adapt as the paper
// states it and observe-adapt with the difference update, the iterations each needs to reach
// max m_i <= tau, or its best max m_i after N iterations. Also the paper's regularization
// comparison on the sim: average drive MSE unregularized, time-regularized, frequency-regularized.
//
//   bench_campaign_strategies [key=value ...]
//     noise_s=180 target_s=60 iterations=10 tau=0.05 kmin=-100 kmax=200 gamma=1e-3
//     roughness=0.02 bumps=6 bump_height=0.04 (the road target, campaign/road_target.hpp)
//     C=1 eps=0.05 points=1000 strategies=frf,linear,pc,pcf,oa,oad
//     forward_taps=kmax forward_lambda=1e-4 (pcf's forward model H and its drive solve)
#include "bench_args.hpp"

#include "rigdrive/campaign/offline_rig.hpp"
#include "rigdrive/campaign/road_target.hpp"
#include "rigdrive/control/strategies.hpp"
#include "rigdrive/limits/forward_correction.hpp"
#include "rigdrive/limits/forward_model.hpp"
#include "rigdrive/signal/excitation.hpp"
#include "rigdrive/signal/metrics.hpp"
#include "rigdrive/sim/trailer.hpp"
#include "rigdrive/sysid/frf.hpp"
#include "rigdrive/sysid/identify.hpp"

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <optional>
#include <string>

using namespace rigdrive;

namespace {

using bench::Args;

struct Outcome {
  std::string name;
  int iterations_to_tau = -1;
  double best = 0.0;
  int best_at = 0;
  double seconds = 0.0;
};

}  // namespace

int main(int argc, char** argv) {
  const std::optional<Args> parsed = bench::parse_args(argc, argv, "bench_campaign_strategies");
  if (!parsed) return 2;
  const Args& args = *parsed;
  const int iterations = static_cast<int>(args.num("iterations", 10));
  const double tau = args.num("tau", 0.05);
  const std::string which = "," + args.text("strategies", "frf,linear,pc,pcf,oa,oad") + ",";
  campaign::OfflineRig rig(std::make_unique<sim::TrailerAxle>(sim::TrailerParams{}));
  const auto t0 = std::chrono::steady_clock::now();
  auto secs = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };

  signal::ExcitationSpec noise;
  noise.duration_s = args.num("noise_s", 180.0);
  noise.start_level = 0.005;
  noise.end_level = 0.025;
  noise.shape = signal::ExcitationShape::FlatVelocity;
  noise.corner_hz = 5.0;
  noise.seed = 1;
  const signal::TimeHistory n = signal::generate_excitation(noise);
  const signal::TimeHistory r = rig.play(n);
  std::printf("noise played: %.1f s  [%.1f s]\n", n.duration(), secs());

  sysid::IdentifyOptions id;
  id.kmin = static_cast<int>(args.num("kmin", -100));
  id.kmax = static_cast<int>(args.num("kmax", 200));
  id.holdout_fraction = 0.2;

  // The paper's comparison (REGULARIZED LEAST SQUARES): the fit each regularizer costs.
  std::printf("\nregularization on the sim (k = %d..%d), average drive MSE [m^2]:\n", id.kmin, id.kmax);
  std::printf("  %-24s %12s %12s\n", "", "train", "held-out");
  struct Reg {
    const char* label;
    sysid::RegularizerKind kind;
    double gamma;
  };
  for (const Reg& reg : {Reg{"unregularized", sysid::RegularizerKind::None, 0.0},
                         Reg{"time (Q_k)", sysid::RegularizerKind::TimeDecay, 1.0},
                         Reg{"frequency (Q_theta)", sysid::RegularizerKind::Band, 1.0}}) {
    sysid::IdentifyOptions o = id;
    o.regularizer.kind = reg.kind;
    o.regularizer.f_low_hz = 0.5;
    o.regularizer.f_up_hz = 50.0;
    o.gamma = reg.gamma;
    try {
      const auto f = sysid::identify_inverse_fir(n, r, o);
      std::printf("  %-24s %12.4g %12.4g   (%s, gamma %g)\n", reg.label, f.fit.train_mse.mean(), f.fit.holdout_mse.mean(),
                  f.fit.regularizer.c_str(), reg.gamma);
    } catch (const std::exception& e) {
      std::printf("  %-24s failed: %s\n", reg.label, e.what());
    }
  }

  id.regularizer.kind = sysid::RegularizerKind::Band;
  id.regularizer.f_low_hz = 0.5;
  id.regularizer.f_up_hz = 50.0;
  id.gamma = args.num("gamma", 1e-3);
  const auto ident = sysid::identify_inverse_fir(n, r, id);
  std::printf("\nHinv for the iterations: band-regularized, gamma %g, held-out drive MSE %.4g  [%.1f s]\n", id.gamma,
              ident.fit.holdout_mse.mean(), secs());
  sysid::FrfOptions frf_opt;
  frf_opt.segment_length = 2048;
  frf_opt.kmin = -1024;
  frf_opt.kmax = 1023;
  const sysid::InverseFir frf = sysid::frf_inverse_fir(n, r, frf_opt);

  campaign::RoadSpec road;
  road.duration_s = args.num("target_s", 60.0);
  road.roughness_level = args.num("roughness", road.roughness_level);
  road.bumps = static_cast<int>(args.num("bumps", road.bumps));
  road.bump_height = args.num("bump_height", road.bump_height);
  const signal::TimeHistory a = campaign::road_target(rig, road);
  std::printf("target: %.0f s, rms %.4g %.4g, tires off the pads %.2f %% of the time\n", a.duration(), signal::rms(a)[0],
              signal::rms(a)[1],
              100.0 * static_cast<double>(rig.liftoff_substeps_last_play()) /
                  (static_cast<double>(a.samples()) * sim::TrailerParams{}.substeps));

  control::IterationOptions it;
  it.max_iterations = iterations;
  it.tau = tau;
  it.correction_band = {.f_low_hz = 0.5, .f_high_hz = 50.0, .transition_hz = 0.5};

  control::NonlinearOptions nl;
  nl.svr.C = args.num("C", 1.0);
  nl.svr.epsilon = args.num("eps", 0.05);
  nl.window = {.first_lag = -6, .last_lag = 6, .stride = 2};
  nl.points_per_record = static_cast<Eigen::Index>(args.num("points", 1000));
  nl.max_points = 6 * nl.points_per_record;
  control::TrainingSet d0(nl);
  d0.add_record(ident.model, n, r, true);
  control::CompositeInverse composite(ident.model);
  const bool composite_needed = which.find(",pc") != std::string::npos || which.find(",oa") != std::string::npos;
  if (composite_needed) {
    composite.set_nonlinear(d0.train());
    std::printf("psi_0 trained on %lld points  [%.1f s]\n", static_cast<long long>(d0.size()), secs());
  }

  std::vector<Outcome> outcomes;
  auto run = [&](const std::string& key, control::Strategy& strategy) {
    if (which.find("," + key + ",") == std::string::npos) return;
    const double start = secs();
    const auto result = control::iterate(rig, strategy, a, it, [&](const control::IterationStep& s) {
      std::printf("  %-23s iter %2d  max m_i %.4f %s  [%.1f s]\n", strategy.name().c_str(), s.iteration, s.max_error_ratio(),
                  s.accepted ? "" : "(rejected)", secs());
      std::fflush(stdout);
    });
    Outcome o{strategy.name(), -1, result.best_step().max_error_ratio(), result.best_step().iteration, secs() - start};
    for (const auto& s : result.steps) {
      if (s.accepted && s.max_error_ratio() <= tau) {
        o.iterations_to_tau = s.iteration;
        break;
      }
    }
    outcomes.push_back(o);
  };
  control::LinearIteration frf_linear([&](const signal::TimeHistory& e) { return frf.apply(e); }, {}, "FRF linear");
  run("frf", frf_linear);
  control::LinearIteration linear([&](const signal::TimeHistory& e) { return ident.model.apply(e); });
  run("linear", linear);
  control::PredictCorrect pc(composite);
  run("pc", pc);
  if (which.find(",pcf,") != std::string::npos) {
    // H from the same noise play, as a campaign identifies it for "predict-correct-forward".
    limits::ForwardOptions fo;
    fo.max_lag = static_cast<int>(args.num("forward_taps", id.kmax));
    fo.regularizer = id.regularizer;
    fo.gamma = id.gamma;
    const limits::ForwardModel forward = limits::identify_forward_fir(n, r, fo).model;
    std::printf("forward model H: k = 0..%d  [%.1f s]\n", fo.max_lag, secs());
    limits::DriveSolveOptions solve;
    solve.lambda = args.num("forward_lambda", 1e-4);
    control::PredictCorrect pcf(composite, {}, limits::forward_correction(forward, a, solve), "predict-correct-forward");
    run("pcf", pcf);
  }
  control::ObserveAdapt oa(composite, d0);
  run("oa", oa);
  control::ObserveAdapt oad(composite, d0, {}, control::AdaptUpdate::model_difference);
  run("oad", oad);

  std::printf("\n%-24s %18s %22s %10s\n", "strategy", "iterations to tau", "best max m_i (iter)", "time [s]");
  for (const auto& o : outcomes) {
    char to_tau[32];
    if (o.iterations_to_tau >= 0) {
      std::snprintf(to_tau, sizeof to_tau, "%d", o.iterations_to_tau);
    } else {
      std::snprintf(to_tau, sizeof to_tau, "not in %d", iterations);
    }
    std::printf("%-24s %18s %15.4f (%2d) %10.1f\n", o.name.c_str(), to_tau, o.best, o.best_at, o.seconds);
  }
  return 0;
}
