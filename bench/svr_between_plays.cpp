// The time between two plays that observe-adapt-diff spends training psi (issue 16): the
// campaign's case replayed, then psi's training timed on exactly the same growing set by the
// baseline (LIBSVM's tolerance 1e-3, a cold start after every drop of an old record, the kernel
// cache at svr.smo.cache_mb) and by the current path (tolerance 1e-2, the warm start kept across
// drops, the whole kernel matrix cached), both in this run. Each iteration's row: points, SMO iterations, support vectors, CPU and wall
// seconds of each, and how far apart the two psi are on the set (RMS of the prediction
// difference over the RMS of the targets: both solve the same dual to the same tolerance).
//
//   bench_svr_between_plays [key=value ...]
//     case=demo                   demo: the demo's road; trailer: the rough road (issue 16)
//     iterations=6 noise_s=180 target_s=60
//     C=1 eps=0.05 points=1000 max_points=6000 window=-6,6,2   psi as in config/campaign-trailer.toml
//     select=0                    1: the current path also chooses C and epsilon by held-out error
//     across=1 whole_cache_mb=256 keep_std=0 tol=0.01   the current path's settings, one at a time
//                                 (control::NonlinearOptions; the baseline: 0, 0, 0 and 1e-3)
#include "bench_args.hpp"

#include "rigdrive/campaign/offline_rig.hpp"
#include "rigdrive/campaign/road_target.hpp"
#include "rigdrive/control/strategies.hpp"
#include "rigdrive/signal/excitation.hpp"
#include "rigdrive/signal/metrics.hpp"
#include "rigdrive/sim/trailer.hpp"
#include "rigdrive/sysid/identify.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

using namespace rigdrive;

namespace {

double cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

// Observe-adapt-diff, keeping every play it is shown so that the training can be replayed.
class Recording : public control::Strategy {
 public:
  explicit Recording(std::unique_ptr<control::ObserveAdapt> inner) : inner_(std::move(inner)) {}
  std::string name() const override { return inner_->name(); }
  signal::TimeHistory first_drive(const signal::TimeHistory& desired) override { return inner_->first_drive(desired); }
  void observe(const signal::TimeHistory& drive, const signal::TimeHistory& response) override {
    plays.emplace_back(drive, response);
    inner_->observe(drive, response);
  }
  signal::TimeHistory propose(const signal::TimeHistory& desired, const signal::TimeHistory& best_drive,
                              const signal::TimeHistory& best_response) override {
    return inner_->propose(desired, best_drive, best_response);
  }
  std::vector<std::pair<signal::TimeHistory, signal::TimeHistory>> plays;

 private:
  std::unique_ptr<control::ObserveAdapt> inner_;
};

struct Timing {
  Eigen::Index points = 0;
  std::int64_t iterations = 0, kernel_rows = 0;
  Eigen::Index support_vectors = 0;
  double cpu = 0, wall = 0, gap = 0;
  bool converged = false;
  control::NonlinearPart psi;
};

Timing train_timed(control::TrainingSet& set) {
  Timing t;
  const double c0 = cpu_seconds();
  const auto w0 = std::chrono::steady_clock::now();
  t.psi = set.train();
  t.cpu = cpu_seconds() - c0;
  t.wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
  t.points = set.size();
  t.iterations = set.last_report().iterations;
  t.kernel_rows = set.last_report().kernel_rows;
  t.converged = set.last_report().converged;
  t.gap = set.last_report().gap;
  t.support_vectors = set.last_report().support_vectors;
  return t;
}

}  // namespace

int main(int argc, char** argv) {
  const std::optional<bench::Args> parsed = bench::parse_args(argc, argv, "bench_svr_between_plays");
  if (!parsed) return 2;
  const bench::Args& args = *parsed;
  const std::string which = args.text("case", "demo");
  campaign::RoadSpec road;
  double noise_level = 0.025;
  if (which == "trailer") {
    road.roughness_level = 0.06;
    road.bump_height = 0.10;
    road.bumps = 20;
    noise_level = 0.04;
  } else if (which != "demo") {
    std::fprintf(stderr, "bench_svr_between_plays: unknown case '%s' (demo, trailer)\n", which.c_str());
    return 2;
  }
  road.duration_s = args.num("target_s", 60.0);
  campaign::OfflineRig rig(std::make_unique<sim::TrailerAxle>(sim::TrailerParams{}));

  signal::ExcitationSpec noise;
  noise.channels = rig.drive_channels();
  noise.duration_s = args.num("noise_s", 180.0);
  noise.start_level = 0.2 * noise_level;
  noise.end_level = noise_level;
  noise.shape = signal::ExcitationShape::FlatVelocity;
  noise.corner_hz = 5.0;
  noise.seed = 1;
  const signal::TimeHistory n = signal::generate_excitation(noise);
  const signal::TimeHistory r = rig.play(n);
  const signal::TimeHistory a = rig.play(campaign::road_drive(road, rig.drive_channels()));

  sysid::IdentifyOptions id;
  id.kmin = -100;
  id.kmax = 200;
  id.holdout_fraction = 0.2;
  id.regularizer.kind = sysid::RegularizerKind::Band;
  id.regularizer.f_low_hz = 0.5;
  id.regularizer.f_up_hz = 50.0;
  id.gamma = 1e-3;
  const sysid::InverseFir hinv = sysid::identify_inverse_fir(n, r, id).model;

  control::NonlinearOptions current;
  current.svr.C = args.num("C", 1.0);
  current.svr.epsilon = args.num("eps", 0.05);
  {
    std::stringstream w(args.text("window", "-6,6,2"));
    std::string f, l, s;
    std::getline(w, f, ',');
    std::getline(w, l, ',');
    std::getline(w, s, ',');
    current.window = {.first_lag = std::atoi(f.c_str()), .last_lag = std::atoi(l.c_str()), .stride = std::atoi(s.c_str())};
  }
  current.points_per_record = static_cast<Eigen::Index>(args.num("points", 1000));
  current.max_points = static_cast<Eigen::Index>(args.num("max_points", 6000));
  control::NonlinearOptions baseline = current;
  baseline.warm_start_across_drops = false;
  baseline.whole_kernel_cache_mb = 0;
  baseline.keep_standardization = false;
  baseline.smo_tolerance = 0;  // svr.smo.tolerance: LIBSVM's 1e-3
  // Knobs of the current path, to measure each change alone.
  current.warm_start_across_drops = args.num("across", 1) > 0;
  current.whole_kernel_cache_mb = args.num("whole_cache_mb", current.whole_kernel_cache_mb);
  current.keep_standardization = args.num("keep_std", 0) > 0;
  current.smo_tolerance = args.num("tol", current.smo_tolerance);
  current.select.enabled = args.num("select", 0) > 0;

  // The plays: one observe-adapt-diff run on the current path.
  control::TrainingSet d0(current);
  d0.add_record(hinv, n, r, true);
  control::CompositeInverse composite(hinv);
  composite.set_nonlinear(d0.train());
  if (d0.selection()) std::printf("# psi_0: %s\n", d0.selection()->describe().c_str());
  Recording strategy(std::make_unique<control::ObserveAdapt>(composite, d0, control::Log{}, control::AdaptUpdate::model_difference));
  control::IterationOptions it;
  it.max_iterations = static_cast<int>(args.num("iterations", 6));
  it.tau = 1e-6;  // every iteration is played: the set grows and then drops, as on a rig
  it.correction_band = {.f_low_hz = 0.5, .f_high_hz = 50.0, .transition_hz = 0.5};
  std::printf("# case %s: observe-adapt-diff on %s; psi: C %g, eps %g, window %s, %lld points per play, at most %lld\n",
              which.c_str(), rig.describe().c_str(), current.svr.C, current.svr.epsilon,
              current.window.describe().c_str(), static_cast<long long>(current.points_per_record),
              static_cast<long long>(current.max_points));
  control::iterate(rig, strategy, a, it, [&](const control::IterationStep& st) {
    std::printf("#   iter %2d  max m_i %.4f%s\n", st.iteration, st.max_error_ratio(), st.accepted ? "" : " (rejected)");
    std::fflush(stdout);
  });

  // The same sets, trained by both paths; psi_0 first (trained before the first play, not between plays).
  control::TrainingSet base(baseline), cur(current);
  base.add_record(hinv, n, r, true);
  cur.add_record(hinv, n, r, true);
  std::printf("# psi_diff: RMS of the two psi's difference on the target over the RMS of the baseline's\n");
  std::printf("# *_rows: kernel rows computed (cache misses); cpu, wall: seconds of the training; '!': not converged\n");
  std::printf("%5s %7s | %9s %7s %8s %8s %9s | %9s %7s %8s %8s %9s | %7s %9s\n", "play", "points", "base_iter", "base_sv", "base_rows",
              "base_cpu", "base_wall", "cur_iter", "cur_sv", "cur_rows", "cur_cpu", "cur_wall", "speedup", "psi_diff");
  double base_total = 0, cur_total = 0;
  for (std::size_t p = 0; p <= strategy.plays.size(); ++p) {
    if (p > 0) {
      base.add_record(hinv, strategy.plays[p - 1].first, strategy.plays[p - 1].second, false);
      cur.add_record(hinv, strategy.plays[p - 1].first, strategy.plays[p - 1].second, false);
    }
    const Timing tb = train_timed(base);
    const Timing tc = train_timed(cur);
    if (p > 0) {
      base_total += tb.cpu;
      cur_total += tc.cpu;
    }
    // Both solve the same dual to the same tolerance: nearly the same psi.
    const Eigen::MatrixXd pb = tb.psi.predict(a.data()), pc = tc.psi.predict(a.data());
    const double diff = std::sqrt((pb - pc).squaredNorm() / std::max(pb.squaredNorm(), 1e-300));
    std::printf("%5s %7lld | %8lld%s %7lld %8lld %8.2f %9.2f | %8lld%s %7lld %8lld %8.2f %9.2f | %7.2f %9.2e\n",
                p == 0 ? "psi_0" : std::to_string(p).c_str(), static_cast<long long>(tc.points), static_cast<long long>(tb.iterations),
                tb.converged ? " " : "!",
                static_cast<long long>(tb.support_vectors), static_cast<long long>(tb.kernel_rows), tb.cpu, tb.wall,
                static_cast<long long>(tc.iterations), tc.converged ? " " : "!", static_cast<long long>(tc.support_vectors),
                static_cast<long long>(tc.kernel_rows), tc.cpu, tc.wall,
                tb.cpu / std::max(tc.cpu, 1e-9), diff);
    if (!tb.converged || !tc.converged)
      std::printf("#   play %zu stopped before its tolerance: final gap %.3g (baseline), %.3g (current)\n", p, tb.gap, tc.gap);
    std::fflush(stdout);
  }
  std::printf("# between plays, CPU s per play: baseline %.2f, current %.2f\n",
              base_total / static_cast<double>(std::max<std::size_t>(strategy.plays.size(), 1)),
              cur_total / static_cast<double>(std::max<std::size_t>(strategy.plays.size(), 1)));
  return 0;
}
