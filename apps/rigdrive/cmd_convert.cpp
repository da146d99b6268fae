// rigdrive convert IN OUT [--float] [--rate HZ]: between RPC III (.drv, .rsp, .tim, .rpc) and CSV,
// chosen by extension. RPC III to RPC III keeps every header record of the input. Prints the
// quantization report of whatever RPC III file it writes.

#include "command.hpp"
#include "output_path.hpp"

#include "rigdrive/io/csv.hpp"
#include "rigdrive/io/rpc3.hpp"

#include <algorithm>
#include <cctype>
#include <iostream>
#include <optional>
#include <stdexcept>
#include <string>

namespace {

enum class Kind { Rpc3, Csv };

std::string extension_of(const std::string& path) {
  const auto slash = path.find_last_of('/');
  const auto dot = path.find_last_of('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
  std::string ext = path.substr(dot + 1);
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

Kind kind_of(const std::string& path) {
  const std::string ext = extension_of(path);
  if (ext == "csv") return Kind::Csv;
  if (ext == "drv" || ext == "rsp" || ext == "tim" || ext == "rpc") return Kind::Rpc3;
  throw std::invalid_argument(path + ": unknown extension '." + ext + "' (use .drv, .rsp, .tim, .rpc or .csv)");
}

struct ConvertArgs {
  std::string in;
  std::string out;
  bool floating_point = false;
  std::optional<double> rate;
};

int run_convert(const ConvertArgs& a) {
  rigdrive::cli::check_output(a.out, {a.in});
  using namespace rigdrive::io;
  const Kind in_kind = kind_of(a.in);
  const Kind out_kind = kind_of(a.out);
  std::optional<Rpc3File> rpc;
  rigdrive::signal::TimeHistory history;
  if (in_kind == Kind::Rpc3) {
    rpc = read_rpc3(a.in);
    history = rpc->history;
    for (const auto& w : rpc->warnings) std::cerr << "rigdrive convert: warning: " << a.in << ": " << w << "\n";
    if (a.rate) std::cerr << "rigdrive convert: --rate ignored: " << a.in << " carries DELTA_T\n";
  } else {
    CsvReadOptions o;
    o.sample_rate_hz = a.rate;
    history = read_csv(a.in, o);
  }
  std::cout << a.in << ": " << history.channels() << " channels, " << history.samples() << " samples at "
            << history.sample_rate() << " Hz\n";
  if (out_kind == Kind::Csv) {
    write_csv(a.out, history);
    std::cout << "wrote " << a.out << "\n";
    return 0;
  }
  Rpc3WriteOptions o = rpc ? options_like(*rpc) : Rpc3WriteOptions{};
  if (!rpc) o.date.reset();  // a new file: stamp it now
  if (a.floating_point) o.floating_point = true;
  o.time_type = extension_of(a.out) == "drv" ? Rpc3TimeType::Drive : Rpc3TimeType::Response;
  const QuantizationReport report = write_rpc3(a.out, history, o);
  std::cout << "wrote " << a.out << "\n" << format_quantization_report(report);
  return 0;
}

rigdrive::cli::Runner setup_convert(CLI::App& app) {
  auto args = std::make_shared<ConvertArgs>();
  app.add_option("IN", args->in, "input file (.drv, .rsp, .tim, .rpc or .csv)")->required();
  app.add_option("OUT", args->out, "output file (.drv, .rsp, .tim, .rpc or .csv)")->required();
  app.add_flag("--float", args->floating_point, "write FLOATING_POINT (float32) instead of scaled 16-bit integers");
  app.add_option("--rate", args->rate, "sample rate in Hz of a CSV input (overrides its time column)")
      ->check(CLI::PositiveNumber);
  return [args] { return run_convert(*args); };
}

}  // namespace

RIGDRIVE_SUBCOMMAND("convert", "Convert time histories between RPC III (.drv/.rsp/.tim) and CSV", setup_convert);
