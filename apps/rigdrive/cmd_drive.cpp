// rigdrive drive solve: the drive for a desired response through the rig's forward model,
// unconstrained (CHOLMOD) or within the actuators' limits (Ipopt), or clipped as rig tools do.

#include "command.hpp"
#include "drive_summary.hpp"

#include "rigdrive/daemon/config_file.hpp"
#include "rigdrive/io/csv.hpp"
#include "rigdrive/io/rpc3.hpp"
#include "rigdrive/limits/clip.hpp"
#include "rigdrive/limits/constrain.hpp"
#include "rigdrive/limits/forward_model.hpp"
#include "rigdrive/signal/metrics.hpp"

#include <cstdio>
#include <iostream>
#include <memory>

namespace {

namespace limits = rigdrive::limits;

struct DriveArgs {
  std::string noise_drive, noise_response, target, output, rig, mode = "refuse";
  int taps = 200;
  double gamma = 1e-2;
  double stroke = 0.0, velocity = 0.0, acceleration = 0.0;
  limits::ConstrainOptions constrain;
};

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

rigdrive::signal::TimeHistory read_history(const std::string& path) {
  if (ends_with(path, ".csv") || ends_with(path, ".CSV")) return rigdrive::io::read_csv(path);
  auto file = rigdrive::io::read_rpc3(path);
  for (const auto& w : file.warnings) std::cerr << "rigdrive drive: warning: " << path << ": " << w << "\n";
  return file.history;
}

std::vector<limits::ActuatorLimits> actuator_limits(const DriveArgs& a, const limits::ForwardModel& model) {
  if (!a.rig.empty()) return limits::limits_for_drive(model.drive_channels(), rigdrive::daemon::load_rig_config(a.rig));
  if (a.stroke > 0.0 || a.velocity > 0.0 || a.acceleration > 0.0) {
    if (!(a.stroke > 0.0 && a.velocity > 0.0 && a.acceleration > 0.0)) {
      throw std::invalid_argument("--stroke, --velocity and --acceleration go together (or use --rig FILE)");
    }
    std::vector<limits::ActuatorLimits> out;
    for (const auto& ch : model.drive_channels()) {
      limits::ActuatorLimits l;
      l.name = ch.name;
      l.stroke_min_m = -a.stroke;
      l.stroke_max_m = a.stroke;
      l.max_velocity_m_s = a.velocity;
      l.max_acceleration_m_s2 = a.acceleration;
      out.push_back(l);
    }
    return out;
  }
  return {};
}

void print_errors(const char* what, const Eigen::VectorXd& e) {
  std::printf("%-34s", what);
  for (Eigen::Index j = 0; j < e.size(); ++j) std::printf(" %.4f", e[j]);
  std::printf("   (mean %.4f)\n", e.mean());
}

int run(const DriveArgs& a) {
  if (a.mode != "optimize" && a.mode != "clip" && a.mode != "refuse" && a.mode != "none") {
    throw std::invalid_argument("--limits '" + a.mode + "': expected optimize, clip, refuse or none");
  }
  const auto noise_drive = read_history(a.noise_drive);
  const auto noise_response = read_history(a.noise_response);
  const auto target = read_history(a.target);
  limits::ForwardOptions fo;
  fo.max_lag = a.taps;
  fo.regularizer.kind = a.gamma > 0.0 ? rigdrive::sysid::RegularizerKind::Ridge : rigdrive::sysid::RegularizerKind::None;
  fo.gamma = a.gamma;
  fo.holdout_fraction = 0.2;
  const limits::ForwardIdentification id = limits::identify_forward_fir(noise_drive, noise_response, fo);
  std::printf("forward FIR: %ld drives -> %ld responses, lags 0..%d, ridge gamma %g; held-out response error ratio",
              static_cast<long>(id.model.drives()), static_cast<long>(id.model.responses()), id.model.max_lag(), a.gamma);
  for (Eigen::Index j = 0; j < id.fit.holdout_error_ratio.size(); ++j) std::printf(" %.3f", id.fit.holdout_error_ratio[j]);
  std::printf("\n");

  const std::vector<limits::ActuatorLimits> lim = actuator_limits(a, id.model);
  if (lim.empty() && a.mode != "none") {
    throw std::invalid_argument("--limits " + a.mode + " needs the actuators' limits: --rig FILE or --stroke/--velocity/--acceleration "
                                "(--limits none writes the unconstrained drive unchecked)");
  }
  rigdrive::signal::TimeHistory drive;
  std::printf("response RMS error ratio through the forward model, per channel:\n");
  if (a.mode == "optimize") {
    const limits::ConstrainedDrive c = limits::constrain_drive(id.model, target, lim, a.constrain);
    print_errors("  unconstrained (CHOLMOD):", c.unconstrained.predicted_error_ratio);
    const auto clipped = limits::clip_drive(c.unconstrained.drive, lim);
    print_errors("  clipped:", rigdrive::signal::rms_error_ratio(target.data(), id.model.apply(clipped.data())));
    print_errors(c.optimizer_ran ? "  constrained (Ipopt):" : "  constrained (no limit was hit):", c.predicted_error_ratio);
    if (c.optimizer_ran) std::printf("  Ipopt: %d windows, %d iterations, %.2f s\n", c.windows, c.iterations, c.seconds);
    drive = c.drive;
  } else {
    const limits::DriveSolution s = limits::solve_drive(id.model, target, a.constrain.solve);
    print_errors("  unconstrained (CHOLMOD):", s.predicted_error_ratio);
    drive = s.drive;
    if (a.mode == "clip") {
      drive = limits::clip_drive(s.drive, lim);
      print_errors("  clipped:", rigdrive::signal::rms_error_ratio(target.data(), id.model.apply(drive.data())));
    } else if (a.mode == "refuse" && !limits::within_limits(drive, lim)) {
      std::cerr << "rigdrive drive: the drive exceeds the actuators' limits and --limits refuse writes nothing:\n"
                << limits::describe(limits::limit_use(drive, lim))
                << "choose --limits optimize (best drive within the limits) or --limits clip\n";
      return 3;
    }
  }
  if (!lim.empty()) std::cout << "limit use:\n" << limits::describe(limits::limit_use(drive, lim));
  rigdrive::io::Rpc3WriteOptions options;
  options.time_type = rigdrive::io::Rpc3TimeType::Drive;
  rigdrive::io::write_rpc3(a.output, drive, options);
  std::printf("wrote %s\n", a.output.c_str());
  rigdrive::cli::print_drive_summary(std::cout, drive);
  return 0;
}

rigdrive::cli::Runner setup(CLI::App& app) {
  auto args = std::make_shared<DriveArgs>();
  app.require_subcommand(1);
  CLI::App* solve = app.add_subcommand("solve", "Solve the drive for a desired response through the forward model");
  solve->footer(
      "Identifies the causal forward FIR (drive -> response, lags 0..--taps) from the noise run, then solves\n"
      "  c = argmin ||W (H*c - a)||^2 + lambda s ||D c||^2   (W = 1/RMS of each target channel)\n"
      "over the whole record with CHOLMOD. --limits decides what happens with the actuators' limits\n"
      "(stroke, velocity, acceleration; from --rig FILE, the daemon's rig.toml, or --stroke/--velocity/--acceleration\n"
      "for every actuator):\n"
      "  refuse    (default) write the drive only if it is within every limit, else exit 3 and say where\n"
      "  optimize  the best drive within the limits (Ipopt, overlapping --window/--overlap, no seams)\n"
      "  clip      clamp the unconstrained drive to the limits, as rig tools do (the response changes)\n"
      "  none      write the unconstrained drive unchecked\n"
      "Prints the response error ratio through the model of the unconstrained, clipped and constrained drives.\n"
      "Example: rigdrive drive solve --noise-drive noise.drv --noise-response noise.rsp --target road.rsp \\\n"
      "           --limits optimize --stroke 0.05 --velocity 1 --acceleration 100 -o road.drv");
  solve->add_option("--noise-drive", args->noise_drive, "noise drive played for identification (.drv or .csv)")->required()->check(CLI::ExistingFile);
  solve->add_option("--noise-response", args->noise_response, "response recorded to it (.rsp or .csv)")->required()->check(CLI::ExistingFile);
  solve->add_option("--target", args->target, "desired response (.rsp or .csv)")->required()->check(CLI::ExistingFile);
  solve->add_option("-o,--output", args->output, "drive file to write (.drv)")->required();
  solve->add_option("--limits", args->mode, "optimize | clip | refuse | none")->capture_default_str();
  solve->add_option("--rig", args->rig, "rig configuration (TOML) with the actuators' limits")->check(CLI::ExistingFile);
  solve->add_option("--stroke", args->stroke, "+- stroke of every actuator [m]");
  solve->add_option("--velocity", args->velocity, "max velocity of every actuator [m/s]");
  solve->add_option("--acceleration", args->acceleration, "max acceleration of every actuator [m/s^2]");
  solve->add_option("--taps", args->taps, "forward FIR's last lag K")->capture_default_str();
  solve->add_option("--gamma", args->gamma, "ridge gamma of the forward identification (0: plain least squares)")->capture_default_str();
  solve->add_option("--lambda", args->constrain.solve.lambda, "relative weight of ||D c||^2")->capture_default_str();
  solve->add_option("--difference", args->constrain.solve.difference_order, "order of D: 0, 1 or 2")->capture_default_str();
  solve->add_option("--window", args->constrain.window_s, "Ipopt window [s] (0: whole record)")->capture_default_str();
  solve->add_option("--overlap", args->constrain.overlap_s, "look-ahead past each window [s]")->capture_default_str();
  solve->add_option("--max-iterations", args->constrain.max_iterations, "Ipopt iterations per window")->capture_default_str();
  return [args]() { return run(*args); };
}

}  // namespace

RIGDRIVE_SUBCOMMAND("drive", "Drive solve through the forward model, within the actuators' limits", setup);
