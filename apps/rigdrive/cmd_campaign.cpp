// `rigdrive campaign run CAMPAIGN.toml [--restart]`: a whole drive development campaign from its
// file (campaign/campaign_spec.hpp documents the keys; config/campaign-trailer.toml is an example).

#include "command.hpp"

#include "rigdrive/campaign/campaign.hpp"
#include "rigdrive/control/iteration.hpp"
#include "rigdrive/telemetry/iteration_publisher.hpp"

#include <iostream>
#include <memory>

namespace {

struct RunArgs {
  std::string file;
  bool restart = false;
  std::string lcm_url;  // overrides [lcm] url
  std::string limits;   // overrides [limits] policy
};

rigdrive::cli::Runner setup(CLI::App& app) {
  app.require_subcommand(1);
  auto* run = app.add_subcommand("run", "Run a campaign, or resume it where it stopped");
  auto args = std::make_shared<RunArgs>();
  run->add_option("CAMPAIGN", args->file, "the campaign file (TOML)")->required()->check(CLI::ExistingFile);
  run->add_flag("--restart", args->restart,
                "start over: the directory's previous journal and plays are moved to superseded-<time>/");
  run->add_option("--lcm", args->lcm_url,
                  "publish each iteration's m_i table on this LCM URL (channel RIGDRIVE_ITERATION; overrides [lcm] url)");
  run->add_option("--limits", args->limits,
                  "what an iteration's drive over the actuators' limits becomes: optimize (the default: the nearest drive "
                  "within them), clip, or refuse (it does not play, and its strategy stops at its best drive); overrides "
                  "[limits] policy")
      ->check(CLI::IsMember({"refuse", "clip", "optimize"}));
  run->footer(
      "Steps: the noise drive, its play, the inverse FIR (and the FRF baseline), psi_0, the desired "
      "response, the iterations of each strategy, the final drives and report.html. Every play is journaled "
      "in the campaign directory (journal.tsv, plays/): run the same command again after a crash or a power "
      "loss and the campaign resumes at the first play it does not have, with nothing played twice. "
      "[rig] kind = \"offline\" runs against an in-process plant of rigdrive-sim as fast as the CPU allows; "
      "kind = \"daemon\" plays every drive on the rig through rigdrived, which checks it against the actuator "
      "limits before arming; kind = \"fmu\" plays each drive through a vehicle model exported as an FMI 2.0 "
      "co-simulation FMU (fmu = \"vehicle.fmu\"; `rigdrive fmu info` lists its variables). A target at another sample rate than the rig's is resampled (target.resample = "
      "false refuses it instead).");
  return [args, run]() -> int {
    if (!run->parsed()) return 2;
    auto spec = rigdrive::campaign::load_campaign_spec(args->file);
    if (!args->limits.empty()) {
      spec.limits.policy = rigdrive::campaign::parse_limit_policy(args->limits);
      // rigdrived says its own limits; any other rig needs them named.
      if (spec.limits.policy != rigdrive::campaign::LimitPolicy::refuse && spec.limits.rig_config.empty() &&
          spec.rig.kind != rigdrive::campaign::RigKind::daemon) {
        throw std::runtime_error("--limits " + args->limits + " needs the actuators' limits: [limits] rig_config = \"rigdrive.toml\" in " + args->file);
      }
    }
    std::cout << rigdrive::campaign::prepare_campaign_directory(spec, args->restart) << "\n";
    const auto rig = rigdrive::campaign::make_rig(spec.rig);
    const std::string url = args->lcm_url.empty() ? spec.lcm_url : args->lcm_url;
    std::unique_ptr<rigdrive::telemetry::IterationPublisher> lcm;
    rigdrive::campaign::CampaignHooks hooks;
    if (!url.empty()) {
      lcm = std::make_unique<rigdrive::telemetry::IterationPublisher>(url);  // fails early, saying how to set up multicast
      std::cout << "publishing every iteration on " << url << " (channel " << rigdrive::telemetry::iteration_channel << ")\n";
      hooks.on_iteration = [&](const std::string& key, const rigdrive::control::IterationStep& step) {
        lcm->publish(spec.name, key, step);
      };
    }
    rigdrive::campaign::run_campaign(spec, *rig, std::cout, hooks);
    if (lcm && lcm->failures() > 0) std::cerr << "rigdrive: " << lcm->failures() << " iteration messages could not be sent on LCM\n";
    return 0;
  };
}

}  // namespace

RIGDRIVE_SUBCOMMAND("campaign", "Run a drive development campaign from its file", setup);
