// rigdrive excite: writes a band-limited random noise drive for system identification.

#include "command.hpp"
#include "drive_summary.hpp"
#include "output_path.hpp"

#include "rigdrive/rig/rig_config_file.hpp"
#include "rigdrive/io/atomic_file.hpp"
#include "rigdrive/io/rpc3.hpp"
#include "rigdrive/limits/excitation_fit.hpp"
#include "rigdrive/signal/excitation.hpp"

#include <iostream>
#include <memory>
#include <sstream>

namespace {

using rigdrive::signal::ExcitationSpec;

struct ExciteArgs {
  ExcitationSpec spec;
  std::string output;
  std::string band = "0.5:50";
  std::string shape = "displacement";
  std::string psd_table;
  std::string names;
  std::string rig;
  double share = 0.8;
  bool floating_point = false;
  CLI::App* app = nullptr;
};

// --rig: the rig's actuators name the channels and set the rate, and the levels are the largest
// within --share of every actuator's limits, unless given; given levels must fit the limits.
void size_to_rig(ExciteArgs& a) {
  const rigdrive::rig::RigConfig rig = rigdrive::rig::load_rig_config(a.rig);
  ExcitationSpec& spec = a.spec;
  if (a.app->count("--channels") && spec.channels != static_cast<Eigen::Index>(rig.actuators.size())) {
    throw std::invalid_argument("--channels " + std::to_string(spec.channels) + ": the rig " + a.rig + " has " +
                                std::to_string(rig.actuators.size()) + " actuators (leave --channels out with --rig)");
  }
  if (a.app->count("--rate") && spec.sample_rate_hz != rig.sample_rate_hz) {
    throw std::invalid_argument("--rate: the rig " + a.rig + " runs at " + std::to_string(rig.sample_rate_hz) +
                                " Hz (leave --rate out with --rig)");
  }
  spec.channels = static_cast<Eigen::Index>(rig.actuators.size());
  spec.sample_rate_hz = rig.sample_rate_hz;
  if (spec.names.empty()) {
    for (const auto& act : rig.actuators) spec.names.push_back(act.name);
  }
  const auto lim = rigdrive::limits::limits_for_drive(rigdrive::signal::generate_excitation(spec).channel_infos(), rig);
  if (a.app->count("--start-level") || a.app->count("--end-level")) {
    rigdrive::limits::require_excitation_fits(spec, lim, a.share);
    return;
  }
  const rigdrive::limits::FittedExcitation fit = rigdrive::limits::fit_excitation(spec, lim, a.share);
  spec = fit.spec;
  std::cout << "noise sized to " << a.rig << ": " << fit.describe() << "\n";
}

std::pair<double, double> parse_band(const std::string& band) {
  const auto colon = band.find(':');
  try {
    if (colon == std::string::npos) throw std::invalid_argument("");
    std::size_t used = 0;
    const double lo = std::stod(band.substr(0, colon), &used);
    if (used != colon) throw std::invalid_argument("");
    const std::string hi_text = band.substr(colon + 1);
    const double hi = std::stod(hi_text, &used);
    if (used != hi_text.size()) throw std::invalid_argument("");
    return {lo, hi};
  } catch (const std::exception&) {
    throw std::invalid_argument("--band '" + band + "': expected LOW:HIGH in Hz, e.g. 0.5:50");
  }
}

rigdrive::cli::Runner setup(CLI::App& app) {
  auto args = std::make_shared<ExciteArgs>();
  auto& s = args->spec;
  app.footer(
      "Write a band-limited random noise drive (RPC III) for system identification: random phases, "
      "channels uncorrelated, amplitude rising linearly from --start-level to --end-level, tapered ends.");
  app.add_option("-o,--output", args->output, "drive file to write (.drv)")->required();
  app.add_option("--channels", s.channels, "number of drive channels")->capture_default_str();
  app.add_option("--rate", s.sample_rate_hz, "sample rate [Hz]")->capture_default_str();
  app.add_option("--duration", s.duration_s, "record length [s]")->capture_default_str();
  app.add_option("--band", args->band, "pass band LOW:HIGH [Hz]")->capture_default_str();
  app.add_option("--shape", args->shape,
                 "spectrum: displacement (flat), velocity or acceleration (flat above --corner), psd (--psd-table)")
      ->capture_default_str();
  app.add_option("--corner", s.corner_hz, "corner frequency of the velocity/acceleration shapes [Hz]")->capture_default_str();
  app.add_option("--psd-table", args->psd_table, "file of 'frequency PSD' lines for --shape psd")->check(CLI::ExistingFile);
  app.add_option("--start-level", s.start_level, "+-3 sigma amplitude at the start [unit]")->capture_default_str();
  app.add_option("--end-level", s.end_level, "+-3 sigma amplitude at the end [unit]")->capture_default_str();
  app.add_option("--taper", s.taper_s, "raised-cosine taper at each end [s]")->capture_default_str();
  app.add_option("--seed", s.seed, "random seed (same seed, same file)")->capture_default_str();
  app.add_option("--unit", s.unit, "unit of the drive channels")->capture_default_str();
  app.add_option("--names", args->names, "comma-separated channel names (default DRIVE1..n)");
  app.add_flag("--float", args->floating_point, "write FLOATING_POINT data instead of scaled 16-bit integers");
  app.add_option("--rig", args->rig,
                 "rig configuration (rigdrived's TOML): channels, rate and names from its actuators, and the levels "
                 "the largest within --share of their stroke, velocity and acceleration (given levels must fit)")
      ->check(CLI::ExistingFile);
  app.add_option("--share", args->share, "with --rig: the share of the binding limit the noise may use")
      ->capture_default_str()
      ->check(CLI::Range(0.01, 1.0));
  args->app = &app;
  return [args]() {
    rigdrive::cli::check_output(args->output, {args->psd_table});
    if (!args->psd_table.empty()) rigdrive::io::require_regular_file(args->psd_table);
    auto& spec = args->spec;
    std::tie(spec.f_low_hz, spec.f_high_hz) = parse_band(args->band);
    spec.shape = rigdrive::signal::parse_excitation_shape(args->shape);
    if (spec.shape == rigdrive::signal::ExcitationShape::UserPsd) {
      if (args->psd_table.empty()) throw std::invalid_argument("--shape psd needs --psd-table FILE");
      spec.user_psd = rigdrive::signal::read_psd_table(args->psd_table);
    }
    if (!args->names.empty()) {
      std::stringstream list(args->names);
      for (std::string name; std::getline(list, name, ',');) spec.names.push_back(name);
    }
    if (!args->rig.empty()) size_to_rig(*args);
    const auto drive = rigdrive::signal::generate_excitation(spec);
    rigdrive::io::Rpc3WriteOptions options;
    options.floating_point = args->floating_point;
    options.time_type = rigdrive::io::Rpc3TimeType::Drive;
    options.date = "";  // no DATE record: the same spec and seed give the same file, byte for byte
    const auto report = rigdrive::io::write_rpc3(args->output, drive, options);
    std::cout << "wrote " << args->output << ": " << to_string(spec.shape) << " noise, " << spec.f_low_hz << "-"
              << spec.f_high_hz << " Hz, level " << spec.start_level << " -> " << spec.end_level << " "
              << spec.unit << " (3 sigma), seed " << spec.seed << "\n";
    rigdrive::cli::print_drive_summary(std::cout, drive);
    std::cout << rigdrive::io::format_quantization_report(report);
    return 0;
  };
}

}  // namespace

RIGDRIVE_SUBCOMMAND("excite", "Write a random noise drive for system identification", setup);
