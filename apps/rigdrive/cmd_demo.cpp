// rigdrive demo: the main job of the README, a full campaign against the embedded simulated rig.

#include "command.hpp"

#include "rigdrive/campaign/demo.hpp"

#include <iostream>
#include <memory>

namespace {

rigdrive::cli::Runner setup(CLI::App& app) {
  auto opt = std::make_shared<rigdrive::campaign::DemoOptions>();
  app.footer(
      "Run a whole campaign against the default nonlinear trailer on the embedded (in-process) rig: "
      "noise drive, identification (time-domain inverse FIR, FRF baseline, SVR), a road-like target that "
      "lifts the tires, and linear, predict-correct and observe-adapt iteration side by side; writes the "
      "drives, responses, model, m_i table and report.html.");
  auto out = std::make_shared<std::string>(opt->output_dir.string());
  app.add_option("-o,--output", *out, "folder for every artifact of the campaign")->capture_default_str();
  app.add_option("--noise-duration", opt->noise_s, "length of the noise drive [s]")->capture_default_str();
  app.add_option("--target-duration", opt->target_s, "length of the desired response [s]")->capture_default_str();
  app.add_option("--iterations", opt->iterations, "iterations per strategy after the first drive")->capture_default_str();
  app.add_option("--kmin", opt->kmin, "first lag of Hinv")->capture_default_str();
  app.add_option("--kmax", opt->kmax, "last lag of Hinv")->capture_default_str();
  app.add_option("--tau", opt->tau, "converged when every m_i <= tau")->capture_default_str();
  app.add_option("--svr-points", opt->svr_points, "observations per played record for psi")->capture_default_str();
  return [opt, out]() {
    opt->output_dir = *out;
    return rigdrive::campaign::run_demo(*opt, std::cout);
  };
}

}  // namespace

RIGDRIVE_SUBCOMMAND("demo", "Run a full campaign against the embedded simulated rig", setup);
