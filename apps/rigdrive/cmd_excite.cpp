// rigdrive excite: writes a band-limited random noise drive for system identification.

#include "command.hpp"
#include "drive_summary.hpp"
#include "output_path.hpp"

#include "rigdrive/io/atomic_file.hpp"
#include "rigdrive/io/rpc3.hpp"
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
  bool floating_point = false;
};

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
