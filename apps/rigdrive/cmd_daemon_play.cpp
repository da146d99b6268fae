// `rigdrive play DRIVE.drv -o RESPONSE.rsp [--target DESIRED.rsp]`: plays a drive through
// rigdrived and writes the recorded response (play window: sample i belongs to drive sample i).
// Shows a progress bar, and with a target the live RMS error ratio is printed at the end.

#include "command.hpp"
#include "output_path.hpp"
#include "play_sentence.hpp"

#include "rigdrive/io/atomic_file.hpp"
#include "rigdrive/io/rpc3.hpp"
#include "rigdrive/link/control_client.hpp"
#include "rigdrive/signal/metrics.hpp"

#include <cstdio>
#include <iostream>
#include <memory>

namespace {

struct PlayOptions {
  std::string drive;
  std::string output;
  std::string target;
  std::string socket = rigdrive::link::default_socket_path;
  bool key_value = false;
};

int run_play(const PlayOptions& o) {
  rigdrive::cli::check_output(o.output, {o.drive, o.target});
  const std::string bytes = rigdrive::io::read_file_bytes(o.drive);
  const auto drive = rigdrive::io::read_rpc3(o.drive).history;  // refuse an unreadable drive here, with the file's name
  rigdrive::link::ControlClient client(o.socket);
  const bool tty = isatty(fileno(stderr)) != 0;
  const auto result = client.play(std::vector<std::uint8_t>(bytes.begin(), bytes.end()),
                                  [&](long long i, long long n, const std::string& state) {
                                    if (!tty) return;
                                    const int width = 40;
                                    const double f = n > 0 && i >= 0 ? static_cast<double>(i + 1) / static_cast<double>(n) : 0.0;
                                    const int filled = static_cast<int>(f * width);
                                    std::fprintf(stderr, "\r[%s%s] %5.1f %% %-8s", std::string(static_cast<std::size_t>(filled), '#').c_str(),
                                                 std::string(static_cast<std::size_t>(width - filled), '.').c_str(), 100.0 * f, state.c_str());
                                  });
  if (tty) std::fprintf(stderr, "\n");
  if (result.refused) {
    std::cerr << "rigdrive: " << result.reply << "\n";
    return 1;
  }
  if (o.key_value) {
    for (const std::string& w : result.warnings) std::cout << w << "\n";
    std::cout << result.reply << "\n";
  }
  if (!result.file.empty()) {
    rigdrive::io::write_file_atomically(o.output, result.file);
    if (o.key_value) std::cout << "response written to " << o.output << "\n";
    if (!o.target.empty()) {
      const auto target = rigdrive::io::read_rpc3(o.target).history;
      const auto response = rigdrive::io::read_rpc3(o.output).history;
      for (Eigen::Index c = 0; c < target.channels(); ++c) {
        const Eigen::Index r = response.find_channel(target.info(c).name);
        if (r < 0) continue;
        const Eigen::Index n = std::min(target.samples(), response.samples());
        const Eigen::VectorXd err = response.channel(r).head(n) - target.channel(c).head(n);
        const double ratio = std::sqrt(err.squaredNorm() / std::max(1e-300, target.channel(c).head(n).squaredNorm()));
        std::cout << "  " << target.info(c).name << ": RMS error ratio " << ratio << "\n";
      }
    }
  }
  if (!o.key_value) {
    std::cout << rigdrive::cli::play_sentence(result.reply, drive.sample_rate(), static_cast<long long>(drive.samples()),
                                              result.file.empty() ? "" : o.output, result.warnings)
              << "\n";
  }
  return result.reply.rfind("done ok", 0) == 0 ? 0 : 1;
}

rigdrive::cli::Runner setup(CLI::App& sub) {
  auto o = std::make_shared<PlayOptions>();
  sub.add_option("drive", o->drive, "drive file (RPC III .drv)")->required()->check(CLI::ExistingFile);
  sub.add_option("-o,--output", o->output, "recorded response (RPC III .rsp)")->required();
  sub.add_option("--target", o->target, "desired response: print each channel's RMS error ratio");
  sub.add_option("--socket", o->socket, "rigdrived's control socket")->capture_default_str();
  sub.add_flag("--key-value", o->key_value,
               "end with the daemon's key=value lines (one `warning channel= sample= value= level=` per response "
               "warning, then done <ok|fault|stopped> lost= samples= missing= last_fault= warnings= recording=) and "
               "the response's path, for scripts, instead of a sentence");
  return [o]() { return run_play(*o); };
}

}  // namespace

RIGDRIVE_SUBCOMMAND("play", "Play a drive on the rig through rigdrived and record the response", setup);
