#include "rigdrive/campaign/demo.hpp"

#include "rigdrive/campaign/offline_rig.hpp"
#include "rigdrive/campaign/report.hpp"
#include "rigdrive/campaign/road_target.hpp"
#include "rigdrive/control/strategies.hpp"
#include "rigdrive/io/rpc3.hpp"
#include "rigdrive/signal/excitation.hpp"
#include "rigdrive/signal/metrics.hpp"
#include "rigdrive/sim/trailer.hpp"
#include "rigdrive/sysid/frf.hpp"
#include "rigdrive/sysid/identify.hpp"
#include "rigdrive/sysid/model_file.hpp"

#include <chrono>
#include <cstdio>
#include <fstream>

namespace rigdrive::campaign {

namespace {

class Clock {
 public:
  double seconds() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count(); }

 private:
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
};

std::string m_text(const Eigen::VectorXd& m) {
  std::string s;
  char b[32];
  for (Eigen::Index i = 0; i < m.size(); ++i) {
    std::snprintf(b, sizeof b, "%s%.4f", i ? " " : "", m[i]);
    s += b;
  }
  return s;
}

}  // namespace

int run_demo(const DemoOptions& opt, std::ostream& out) {
  namespace fs = std::filesystem;
  fs::create_directories(opt.output_dir);
  const auto file = [&](const std::string& name) { return (opt.output_dir / name).string(); };
  Clock clock;
  char line[256];
  auto say = [&](const std::string& s) {
    std::snprintf(line, sizeof line, "[%6.1f s] ", clock.seconds());
    out << line << s << "\n" << std::flush;
  };

  OfflineRig rig(std::make_unique<sim::TrailerAxle>(sim::TrailerParams{}));
  say("rig: " + rig.describe() + " (nonlinear trailer rear axle: tire liftoff, bump stops, asymmetric damping)");

  // 1-2. Excite and record.
  signal::ExcitationSpec noise_spec;
  noise_spec.duration_s = opt.noise_s;
  noise_spec.start_level = 0.005;
  noise_spec.end_level = 0.025;
  noise_spec.seed = 1;
  // Flat velocity above 5 Hz keeps the noise inside the servo valves' flow (1 m/s): a flat
  // displacement spectrum to 50 Hz at +-25 mm would ask for 4 m/s.
  noise_spec.shape = signal::ExcitationShape::FlatVelocity;
  noise_spec.corner_hz = 5.0;
  const signal::TimeHistory noise = signal::generate_excitation(noise_spec);
  io::Rpc3WriteOptions drive_file;
  drive_file.time_type = io::Rpc3TimeType::Drive;
  io::Rpc3WriteOptions response_file;
  response_file.time_type = io::Rpc3TimeType::Response;
  io::write_rpc3(file("noise.drv"), noise, drive_file);
  const signal::TimeHistory noise_response = rig.play(noise);
  io::write_rpc3(file("noise.rsp"), noise_response, response_file);
  say("noise drive played: " + std::to_string(noise.samples()) + " samples, 0.5-50 Hz (flat velocity above 5 Hz), +-5 mm rising to +-25 mm");

  // 3. Identify.
  sysid::IdentifyOptions id;
  id.kmin = opt.kmin;
  id.kmax = opt.kmax;
  id.regularizer.kind = sysid::RegularizerKind::Band;
  id.regularizer.f_low_hz = 0.5;
  id.regularizer.f_up_hz = 50.0;
  id.gamma = 1e-3;
  id.holdout_fraction = 0.2;
  const sysid::Identification ident = sysid::identify_inverse_fir(noise, noise_response, id);
  sysid::write_model_file(file("hinv.mat"), ident.model, &ident.fit);
  std::snprintf(line, sizeof line, "Hinv identified (k = %d..%d, band-regularized): drive MSE train %.3g, held-out %.3g m^2",
                opt.kmin, opt.kmax, ident.fit.train_mse.mean(), ident.fit.holdout_mse.mean());
  say(line);
  sysid::FrfOptions frf_opt;
  frf_opt.segment_length = 2048;
  frf_opt.kmin = -1024;
  frf_opt.kmax = 1023;
  const sysid::InverseFir frf_inverse = sysid::frf_inverse_fir(noise, noise_response, frf_opt);
  say("FRF baseline (H1, Welch 2048, SVD-truncated inverse) identified");

  // 4. psi_0 on the residuals of Hinv.
  control::NonlinearOptions nl;
  nl.window = {.first_lag = -6, .last_lag = 6, .stride = 2};
  nl.svr.C = 1.0;
  nl.svr.epsilon = 0.05;
  nl.points_per_record = 1000;
  nl.max_points = 6000;
  control::TrainingSet d0(nl);
  d0.add_record(ident.model, noise, noise_response, true);
  control::CompositeInverse composite(ident.model);
  composite.set_nonlinear(d0.train([&](const std::string& s) { say("psi_0: " + s); }));

  // 5. The desired response.
  RoadSpec road;
  road.duration_s = opt.target_s;
  const signal::TimeHistory desired = road_target(rig, road);
  io::write_rpc3(file("desired.rsp"), desired, response_file);
  std::snprintf(line, sizeof line, "desired response: %.0f s of road with %d bumps/potholes; tires off the pads for %.2f %% of the time",
                desired.duration(), road.bumps,
                100.0 * static_cast<double>(rig.liftoff_substeps_last_play()) /
                    (static_cast<double>(desired.samples()) * sim::TrailerParams{}.substeps));
  say(line);

  // 6. Iterate.
  control::IterationOptions it;
  it.max_iterations = opt.iterations;
  it.tau = opt.tau;
  it.correction_band = {.f_low_hz = 0.5, .f_high_hz = 50.0, .transition_hz = 0.5};
  struct Run {
    std::string key;
    std::unique_ptr<control::Strategy> strategy;
    control::IterationResult result;
  };
  std::vector<Run> runs;
  runs.push_back({"frf_linear", std::make_unique<control::LinearIteration>(
                                    [&](const signal::TimeHistory& e) { return frf_inverse.apply(e); }, Eigen::VectorXd{}, "FRF linear"), {}});
  runs.push_back({"linear", std::make_unique<control::LinearIteration>(
                                [&](const signal::TimeHistory& e) { return ident.model.apply(e); }, Eigen::VectorXd{}, "linear"), {}});
  runs.push_back({"predict_correct", std::make_unique<control::PredictCorrect>(composite), {}});
  runs.push_back({"observe_adapt", std::make_unique<control::ObserveAdapt>(composite, d0, [&](const std::string& s) { say("  observe-adapt: " + s); }), {}});
  for (auto& run : runs) {
    say("iterating: " + run.strategy->name());
    run.result = control::iterate(rig, *run.strategy, desired, it, [&](const control::IterationStep& s) {
      say("  " + run.strategy->name() + " iteration " + std::to_string(s.iteration) + ": m_i = " + m_text(s.error_ratio) +
          (s.accepted ? "" : "  (" + s.note + ")"));
    });
    io::write_rpc3(file("drive_" + run.key + ".drv"), run.result.best_step().drive, drive_file);
    io::write_rpc3(file("response_" + run.key + ".rsp"), run.result.best_step().response, response_file);
  }

  // The m_i table, side by side: max over channels per iteration and strategy.
  out << "\nmax m_i per iteration (tau = " << opt.tau << "; '*' the iteration's drive was rejected: its error grew)\n";
  std::snprintf(line, sizeof line, "%5s", "iter");
  out << line;
  for (const auto& run : runs) {
    std::snprintf(line, sizeof line, " %16s", run.strategy->name().c_str());
    out << line;
  }
  out << "\n";
  std::ofstream csv(file("iterations.csv"));
  csv << "strategy,iteration,accepted";
  for (Eigen::Index c = 0; c < desired.channels(); ++c) csv << ",m_" << desired.info(c).name;
  csv << "\n";
  for (int i = 0; i <= opt.iterations; ++i) {
    std::snprintf(line, sizeof line, "%5d", i);
    out << line;
    for (const auto& run : runs) {
      if (static_cast<std::size_t>(i) < run.result.steps.size()) {
        const auto& s = run.result.steps[static_cast<std::size_t>(i)];
        std::snprintf(line, sizeof line, " %15.4f%s", s.max_error_ratio(), s.accepted ? " " : "*");
      } else {
        std::snprintf(line, sizeof line, " %16s", "");
      }
      out << line;
    }
    out << "\n";
  }
  for (const auto& run : runs) {
    for (const auto& s : run.result.steps) {
      csv << run.key << "," << s.iteration << "," << (s.accepted ? 1 : 0);
      for (Eigen::Index c = 0; c < s.error_ratio.size(); ++c) csv << "," << s.error_ratio[c];
      csv << "\n";
    }
  }
  out << "\n";
  for (const auto& run : runs) {
    std::snprintf(line, sizeof line, "%-16s best max m_i %.4f at iteration %d: %s\n", run.strategy->name().c_str(),
                  run.result.best_step().max_error_ratio(), run.result.best_step().iteration, run.result.stop_reason.c_str());
    out << line;
  }

  // 7. The report.
  ReportInput report{.desired = desired, .linear_model = ident.model, .frf_model = frf_inverse, .runs = {}};
  for (const auto& run : runs) report.runs.push_back({run.strategy->name(), &run.result});
  write_report(file("report.html"), report);
  say("wrote " + file("report.html") + " and the drives, responses, model and iterations.csv in " + opt.output_dir.string());
  return 0;
}

}  // namespace rigdrive::campaign
