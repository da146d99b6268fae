// rigdrive drive identify | solve: the rig's forward model from a noise run, saved to a file;
// the drive for a desired response through it, unconstrained (CHOLMOD) or within the actuators'
// limits (Ipopt), or clipped as rig tools do.

#include "command.hpp"
#include "output_path.hpp"
#include "drive_summary.hpp"

#include "rigdrive/rig/rig_config_file.hpp"
#include "rigdrive/io/csv.hpp"
#include "rigdrive/io/rpc3.hpp"
#include "rigdrive/limits/clip.hpp"
#include "rigdrive/limits/constrain.hpp"
#include "rigdrive/limits/forward_model.hpp"
#include "rigdrive/limits/forward_model_file.hpp"
#include "rigdrive/signal/metrics.hpp"
#include "rigdrive/signal/sample_rate.hpp"

#include <cmath>
#include <cstdio>
#include <iostream>
#include <limits>
#include <memory>

namespace {

namespace limits = rigdrive::limits;
using rigdrive::signal::TimeHistory;

constexpr double kNotGiven = std::numeric_limits<double>::quiet_NaN();

struct DriveArgs {
  std::string noise_drive, noise_response, forward_model, target, output, rig, mode = "refuse";
  int taps = 200;
  double gamma = 1e-2;
  double holdout = 0.2;
  double stroke = kNotGiven, velocity = kNotGiven, acceleration = kNotGiven;
  limits::ConstrainOptions constrain;
  CLI::App* identify = nullptr;
  CLI::App* solve = nullptr;
};

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

TimeHistory read_history(const std::string& path) {
  if (ends_with(path, ".csv") || ends_with(path, ".CSV")) return rigdrive::io::read_csv(path);
  auto file = rigdrive::io::read_rpc3(path);
  for (const auto& w : file.warnings) std::cerr << "rigdrive drive: warning: " << path << ": " << w << "\n";
  return file.history;
}

std::string channel_list(const std::vector<rigdrive::signal::ChannelInfo>& ch) {
  std::string s;
  for (const auto& c : ch) s += (s.empty() ? "" : ", ") + c.name;
  return s;
}

limits::ForwardIdentification identify(const DriveArgs& a) {
  limits::ForwardOptions fo;
  fo.max_lag = a.taps;
  fo.regularizer.kind = a.gamma > 0.0 ? rigdrive::sysid::RegularizerKind::Ridge : rigdrive::sysid::RegularizerKind::None;
  fo.gamma = a.gamma;
  fo.holdout_fraction = a.holdout;
  const TimeHistory drive = read_history(a.noise_drive), response = read_history(a.noise_response);
  limits::ForwardIdentification id;
  try {
    id = limits::identify_forward_fir(drive, response, fo);
  } catch (const rigdrive::sysid::SingularSystemError& e) {
    // sysid's advice names its own options; here the ridge is the only regularizer.
    throw std::runtime_error("the noise run does not determine every tap of the forward model (" + std::string(e.what()) +
                             ")\n  for 'rigdrive drive': raise --gamma above 0 (ridge), or lower --taps");
  }
  std::printf("forward FIR: %ld drives -> %ld responses, lags 0..%d, ridge gamma %g; %s response error ratio",
              static_cast<long>(id.model.drives()), static_cast<long>(id.model.responses()), id.model.max_lag(), a.gamma,
              id.fit.holdout_error_ratio.size() ? "held-out" : "train");
  const Eigen::VectorXd& e = id.fit.holdout_error_ratio.size() ? id.fit.holdout_error_ratio : id.fit.train_error_ratio;
  for (Eigen::Index j = 0; j < e.size(); ++j) std::printf(" %.3f", e[j]);
  std::printf("\n");
  return id;
}

std::vector<limits::ActuatorLimits> actuator_limits(const DriveArgs& a, const limits::ForwardModel& model) {
  const bool any = !std::isnan(a.stroke) || !std::isnan(a.velocity) || !std::isnan(a.acceleration);
  if (!a.rig.empty()) {
    if (any) throw std::invalid_argument("give the limits by --rig FILE or by --stroke/--velocity/--acceleration, not both");
    return limits::limits_for_drive(model.drive_channels(), rigdrive::rig::load_rig_config(a.rig));
  }
  if (!any) return {};
  if (std::isnan(a.stroke) || std::isnan(a.velocity) || std::isnan(a.acceleration)) {
    throw std::invalid_argument("--stroke, --velocity and --acceleration go together (or use --rig FILE)");
  }
  // Non-positive values are not refused here: validate_limits says so per actuator, and the
  // unconstrained drive is kept (keep_unconstrained).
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

void print_errors(const char* what, const Eigen::VectorXd& e) {
  std::printf("%-34s", what);
  for (Eigen::Index j = 0; j < e.size(); ++j) std::printf(" %.4f", e[j]);
  std::printf("   (mean %.4f)\n", e.mean());
}

void write_drive(const std::string& path, const TimeHistory& drive) {
  rigdrive::io::Rpc3WriteOptions options;
  options.time_type = rigdrive::io::Rpc3TimeType::Drive;
  rigdrive::io::write_rpc3(path, drive, options);
}

// Where the unconstrained drive goes when no drive within the limits was found: beside the
// output, named so that nobody takes it for a drive that respects them.
std::string unconstrained_path(const std::string& output) {
  const std::string stem = ends_with(output, ".drv") ? output.substr(0, output.size() - 4) : output;
  return stem + ".unconstrained.drv";
}

// The limits are infeasible, or the constrained solve failed: keep the unconstrained drive (the
// expensive part, and what the engineer needs to judge the limits), say why, exit 4.
int keep_unconstrained(const DriveArgs& a, const std::string& why, const limits::DriveSolution& free,
                       const std::vector<limits::ActuatorLimits>& lim) {
  const std::string kept = unconstrained_path(a.output);
  write_drive(kept, free.drive);
  std::cerr << "rigdrive drive: no drive within the actuators' limits: " << why << "\n"
            << "  " << a.output << " was not written. The unconstrained drive is kept in " << kept
            << " (it does NOT respect the limits; response error ratio through the model";
  for (Eigen::Index j = 0; j < free.predicted_error_ratio.size(); ++j) std::cerr << " " << free.predicted_error_ratio[j];
  std::cerr << ")\n";
  bool usable = true;
  try {
    limits::validate_limits(lim, free.drive.channels());
  } catch (const std::invalid_argument&) {
    usable = false;
  }
  if (usable) std::cerr << "  its limit use:\n" << limits::describe(limits::limit_use(free.drive, lim));
  return 4;
}

int run_identify(const DriveArgs& a) {
  rigdrive::cli::check_output(a.output, {a.noise_drive, a.noise_response});
  const limits::ForwardIdentification id = identify(a);
  limits::write_forward_model_file(a.output, id.model, &id.fit);
  std::printf("wrote %s (drives %s; responses %s)\n", a.output.c_str(), channel_list(id.model.drive_channels()).c_str(),
              channel_list(id.model.response_channels()).c_str());
  return 0;
}

int run_solve(const DriveArgs& a) {
  rigdrive::cli::check_output(a.output, {a.noise_drive, a.noise_response, a.forward_model, a.target, a.rig});
  if (a.mode != "optimize" && a.mode != "clip" && a.mode != "refuse" && a.mode != "none") {
    throw std::invalid_argument("--limits '" + a.mode + "': expected optimize, clip, refuse or none");
  }
  const bool from_noise = !a.noise_drive.empty() || !a.noise_response.empty();
  if (from_noise == !a.forward_model.empty()) {
    throw std::invalid_argument("give the forward model either as --forward-model FILE (from 'rigdrive drive identify') or "
                                "as a noise run --noise-drive D --noise-response R, not both and not neither");
  }
  if (from_noise && (a.noise_drive.empty() || a.noise_response.empty())) {
    throw std::invalid_argument("--noise-drive and --noise-response go together");
  }
  if (!from_noise && (a.solve->count("--taps") || a.solve->count("--gamma"))) {
    throw std::invalid_argument("--taps and --gamma are for identifying from a noise run; the model in " +
                                a.forward_model + " is already identified");
  }
  limits::ForwardModel model;
  std::string model_name;
  if (from_noise) {
    model = identify(a).model;
    model_name = "the forward model identified from " + a.noise_drive;
  } else {
    model = limits::read_forward_model_file(a.forward_model).model;
    model_name = "the forward model " + a.forward_model;
    std::printf("forward FIR from %s: %ld drives -> %ld responses, lags 0..%d\n", a.forward_model.c_str(),
                static_cast<long>(model.drives()), static_cast<long>(model.responses()), model.max_lag());
  }
  TimeHistory target = read_history(a.target);
  if (target.channels() != model.responses()) {
    throw std::invalid_argument(a.target + ": the target has " + std::to_string(target.channels()) + " channels (" +
                                channel_list(target.channel_infos()) + "), " + model_name + " has " +
                                std::to_string(model.responses()) + " responses (" +
                                channel_list(model.response_channels()) + "): give one target channel per response, in that order");
  }
  if (!rigdrive::signal::same_rate(target, model.sample_rate())) {
    throw std::invalid_argument(a.target + ": sampled at " +
                                rigdrive::signal::describe_rates(target, model.sample_rate(), "the rate of " + model_name) +
                                ": resample the target first");
  }
  target.set_sample_rate(model.sample_rate());

  const std::vector<limits::ActuatorLimits> lim = actuator_limits(a, model);
  if (lim.empty() && a.mode != "none") {
    throw std::invalid_argument("--limits " + a.mode + " needs the actuators' limits: --rig FILE or --stroke/--velocity/--acceleration "
                                "(--limits none writes the unconstrained drive unchecked)");
  }
  if (!lim.empty()) {
    try {
      limits::validate_limits(lim, model.drives());
    } catch (const std::invalid_argument& e) {
      return keep_unconstrained(a, e.what(), limits::solve_drive(model, target, a.constrain.solve), lim);
    }
  }
  TimeHistory drive;
  std::printf("response RMS error ratio through the forward model, per channel:\n");
  if (a.mode == "optimize") {
    limits::ConstrainedDrive c;
    try {
      c = limits::constrain_drive(model, target, lim, a.constrain);
    } catch (const limits::LimitsError& e) {
      return keep_unconstrained(a, e.what(), e.unconstrained(), lim);
    }
    print_errors("  unconstrained (CHOLMOD):", c.unconstrained.predicted_error_ratio);
    const auto clipped = limits::clip_drive(c.unconstrained.drive, lim);
    print_errors("  clipped:", rigdrive::signal::rms_error_ratio(target.data(), model.apply(clipped.data())));
    print_errors(c.optimizer_ran ? "  constrained (Ipopt):" : "  constrained (no limit was hit):", c.predicted_error_ratio);
    if (c.optimizer_ran) std::printf("  Ipopt: %d windows, %d iterations, %.2f s\n", c.windows, c.iterations, c.seconds);
    drive = c.drive;
  } else {
    const limits::DriveSolution s = limits::solve_drive(model, target, a.constrain.solve);
    print_errors("  unconstrained (CHOLMOD):", s.predicted_error_ratio);
    drive = s.drive;
    if (a.mode == "clip") {
      drive = limits::clip_drive(s.drive, lim);
      print_errors("  clipped:", rigdrive::signal::rms_error_ratio(target.data(), model.apply(drive.data())));
    } else if (a.mode == "refuse" && !limits::within_limits(drive, lim)) {
      std::cerr << "rigdrive drive: the drive exceeds the actuators' limits and --limits refuse writes nothing:\n"
                << limits::describe(limits::limit_use(drive, lim))
                << "choose --limits optimize (best drive within the limits) or --limits clip\n";
      return 3;
    }
  }
  if (!lim.empty()) std::cout << "limit use:\n" << limits::describe(limits::limit_use(drive, lim));
  write_drive(a.output, drive);
  std::printf("wrote %s\n", a.output.c_str());
  rigdrive::cli::print_drive_summary(std::cout, drive);
  return 0;
}

void identification_options(CLI::App* app, DriveArgs& a) {
  app->add_option("--taps", a.taps, "forward FIR's last lag K (lags 0..K)")->capture_default_str()->check(CLI::Range(0, 100000));
  app->add_option("--gamma", a.gamma, "ridge gamma of the forward identification (0: plain least squares)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
}

rigdrive::cli::Runner setup(CLI::App& app) {
  auto args = std::make_shared<DriveArgs>();
  app.require_subcommand(1);

  CLI::App* identify = app.add_subcommand("identify", "Identify the rig's forward model from a noise run and save it");
  args->identify = identify;
  identify->footer(
      "Identifies the causal forward FIR H (drive -> response, lags 0..--taps) by the least squares of\n"
      "'rigdrive sysid' with the roles swapped, and writes it as a MAT file (format rigdrive.forward_fir:\n"
      "H is responses x drives x lags; scipy.io.loadmat and MATLAB open it). 'rigdrive drive solve\n"
      "--forward-model FILE' then solves drives without identifying again.\n"
      "Example: rigdrive drive identify --noise-drive noise.drv --noise-response noise.rsp --taps 200 -o forward.mat");
  identify->add_option("--noise-drive", args->noise_drive, "noise drive played for identification (.drv or .csv)")->required()->check(CLI::ExistingFile);
  identify->add_option("--noise-response", args->noise_response, "response recorded to it (.rsp or .csv)")->required()->check(CLI::ExistingFile);
  identification_options(identify, *args);
  identify->add_option("--holdout", args->holdout, "last fraction of the record kept out of the fit, to report its error")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 0.9));
  identify->add_option("-o,--output", args->output, "forward model file to write (.mat)")->required();

  CLI::App* solve = app.add_subcommand("solve", "Solve the drive for a desired response through the forward model");
  args->solve = solve;
  solve->footer(
      "The forward model comes from --forward-model FILE ('rigdrive drive identify'), or is identified\n"
      "from the noise run (--noise-drive, --noise-response, lags 0..--taps). The drive solves\n"
      "  c = argmin ||W (H*c - a)||^2 + lambda s ||D c||^2   (W = 1/RMS of each target channel)\n"
      "over the whole record with CHOLMOD. --limits decides what happens with the actuators' limits\n"
      "(stroke, velocity, acceleration; from --rig FILE, the daemon's rig.toml, or --stroke/--velocity/--acceleration\n"
      "for every actuator):\n"
      "  refuse    (default) write the drive only if it is within every limit, else exit 3 and say where\n"
      "  optimize  the best drive within the limits (Ipopt, overlapping --window/--overlap, no seams)\n"
      "  clip      clamp the unconstrained drive to the limits, as rig tools do (the response changes)\n"
      "  none      write the unconstrained drive unchecked\n"
      "When the limits are infeasible (an empty stroke, a limit <= 0) or Ipopt finds no drive within them,\n"
      "OUTPUT is not written: the unconstrained drive goes to OUTPUT.unconstrained.drv, and the exit status is 4.\n"
      "Prints the response error ratio through the model of the unconstrained, clipped and constrained drives.\n"
      "Example: rigdrive drive solve --forward-model forward.mat --target road.rsp \\\n"
      "           --limits optimize --stroke 0.05 --velocity 1 --acceleration 100 -o road.drv");
  solve->add_option("--forward-model", args->forward_model, "forward model file from 'rigdrive drive identify'")->check(CLI::ExistingFile);
  solve->add_option("--noise-drive", args->noise_drive, "noise drive played for identification (.drv or .csv)")->check(CLI::ExistingFile);
  solve->add_option("--noise-response", args->noise_response, "response recorded to it (.rsp or .csv)")->check(CLI::ExistingFile);
  solve->add_option("--target", args->target, "desired response (.rsp or .csv)")->required()->check(CLI::ExistingFile);
  solve->add_option("-o,--output", args->output, "drive file to write (.drv)")->required();
  solve->add_option("--limits", args->mode, "optimize | clip | refuse | none")->capture_default_str();
  solve->add_option("--rig", args->rig, "rig configuration (TOML) with the actuators' limits")->check(CLI::ExistingFile);
  solve->add_option("--stroke", args->stroke, "+- stroke of every actuator [m]");
  solve->add_option("--velocity", args->velocity, "max velocity of every actuator [m/s]");
  solve->add_option("--acceleration", args->acceleration, "max acceleration of every actuator [m/s^2]");
  identification_options(solve, *args);
  solve->add_option("--lambda", args->constrain.solve.lambda, "relative weight of ||D c||^2")->capture_default_str();
  solve->add_option("--difference", args->constrain.solve.difference_order, "order of D: 0, 1 or 2")->capture_default_str();
  solve->add_option("--window", args->constrain.window_s, "Ipopt window [s] (0: whole record)")->capture_default_str();
  solve->add_option("--overlap", args->constrain.overlap_s, "look-ahead past each window [s]")->capture_default_str();
  solve->add_option("--max-iterations", args->constrain.max_iterations, "Ipopt iterations per window")->capture_default_str();
  return [args]() { return args->identify->parsed() ? run_identify(*args) : run_solve(*args); };
}

}  // namespace

RIGDRIVE_SUBCOMMAND("drive", "Forward model and drive solve, within the actuators' limits", setup);
