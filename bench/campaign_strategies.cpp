// The strategies measured on the default nonlinear trailer, from the same identification data:
// iterations to max m_i <= 0.05, or the best m_i after N iterations, for linear iteration with
// the time-domain inverse, predict-correct and observe-adapt.
//   bench_campaign_strategies [noise_s] [target_s] [iterations]
#include "rigdrive/campaign/offline_rig.hpp"
#include "rigdrive/campaign/road_target.hpp"
#include "rigdrive/control/strategies.hpp"
#include "rigdrive/signal/excitation.hpp"
#include "rigdrive/signal/metrics.hpp"
#include "rigdrive/sim/trailer.hpp"
#include "rigdrive/sysid/identify.hpp"

#include <chrono>
#include <cstdio>
#include <cstdlib>

using namespace rigdrive;

int main(int argc, char** argv) {
  const double noise_s = argc > 1 ? std::atof(argv[1]) : 120.0;
  const double target_s = argc > 2 ? std::atof(argv[2]) : 60.0;
  const int iterations = argc > 3 ? std::atoi(argv[3]) : 10;
  const int kmin = argc > 4 ? std::atoi(argv[4]) : -100;
  const int kmax = argc > 5 ? std::atoi(argv[5]) : 200;
  campaign::OfflineRig rig(std::make_unique<sim::TrailerAxle>(sim::TrailerParams{}));
  auto t0 = std::chrono::steady_clock::now();
  auto secs = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };

  signal::ExcitationSpec noise;
  noise.duration_s = noise_s;
  noise.seed = 1;
  const signal::TimeHistory n = signal::generate_excitation(noise);
  const signal::TimeHistory r = rig.play(n);
  std::printf("noise played: %.1f s (liftoff substeps %ld)  [%.1f s]\n", n.duration(), rig.liftoff_substeps_last_play(), secs());

  sysid::IdentifyOptions id;
  id.kmin = kmin;
  id.kmax = kmax;
  id.regularizer.kind = sysid::RegularizerKind::Band;
  id.regularizer.f_low_hz = 0.5;
  id.regularizer.f_up_hz = 50.0;
  id.gamma = argc > 6 ? std::atof(argv[6]) : 1e-3;
  const auto ident = sysid::identify_inverse_fir(n, r, id);
  std::printf("Hinv identified: train mse %g %g  [%.1f s]\n", ident.fit.train_mse[0], ident.fit.train_mse[1], secs());

  campaign::RoadSpec road;
  road.duration_s = target_s;
  const signal::TimeHistory a = campaign::road_target(rig, road);
  std::printf("target: liftoff substeps %ld, rms %g %g\n", rig.liftoff_substeps_last_play(), signal::rms(a)[0], signal::rms(a)[1]);

  control::IterationOptions it;
  it.max_iterations = iterations;
  it.tau = 0.05;
  it.correction_band = {.f_low_hz = 0.5, .f_high_hz = 50.0, .transition_hz = 0.5};
  auto show = [&](const char* name) {
    return [name, &secs](const control::IterationStep& s) {
      std::printf("  %-16s iter %2d  m = %.4f %.4f %s  [%.1f s]\n", name, s.iteration, s.error_ratio[0], s.error_ratio[1],
                  s.accepted ? "" : "(rejected)", secs());
    };
  };
  control::LinearIteration linear([&](const signal::TimeHistory& e) { return ident.model.apply(e); });
  auto lin = control::iterate(rig, linear, a, it, show("linear"));

  control::NonlinearOptions nl;
  nl.svr.C = argc > 7 ? std::atof(argv[7]) : 1.0;
  nl.svr.epsilon = argc > 8 ? std::atof(argv[8]) : 0.05;
  nl.window = {.first_lag = -6, .last_lag = 6, .stride = 2};
  nl.points_per_record = argc > 9 ? std::atoi(argv[9]) : 1500;
  nl.max_points = 4 * nl.points_per_record;
  nl.svr.smo.progress_every = 20000;
  nl.svr.smo.progress = [](const svr::SmoProgress& p) { std::printf("      smo %lld gap %g active %lld sv %lld\n", static_cast<long long>(p.iterations), p.gap, static_cast<long long>(p.active), static_cast<long long>(p.support_vectors)); return true; };
  control::TrainingSet d0(nl);
  d0.add_record(ident.model, n, r, true);
  control::CompositeInverse composite(ident.model);
  composite.set_nonlinear(d0.train([](const std::string& s) { std::printf("    %s\n", s.c_str()); }));
  std::printf("psi_0 trained [%.1f s]\n", secs());
  control::ObserveAdapt oa(composite, d0, [](const std::string& s) { std::printf("    %s\n", s.c_str()); });
  auto obs = control::iterate(rig, oa, a, it, show("observe-adapt"));
  control::PredictCorrect pc(composite);
  auto pcr = control::iterate(rig, pc, a, it, show("predict-correct"));
  return 0;
}
