// Step 5 of a campaign (campaign_steps.hpp): the desired response.
#include "campaign_steps.hpp"

#include "rigdrive/campaign/road_target.hpp"
#include "rigdrive/io/rpc3.hpp"
#include "rigdrive/signal/filter.hpp"
#include "rigdrive/signal/sample_rate.hpp"

#include <stdexcept>

namespace rigdrive::campaign {

namespace {

// The desired response at the rig's rate with the rig's response channels, or a clear refusal.
signal::TimeHistory load_target(const TargetStep& t, control::Rig& rig, Progress& p) {
  signal::TimeHistory target = io::read_rpc3(t.file.string()).history;
  if (target.channels() != rig.response_channels()) {
    throw std::runtime_error(t.file.string() + ": the target has " + std::to_string(target.channels()) +
                             " channels, the rig records " + std::to_string(rig.response_channels()) +
                             " responses; give a target with one channel per response, in the rig's order");
  }
  if (target.samples() < 2) {
    throw std::runtime_error(t.file.string() + ": the target holds " + std::to_string(target.samples()) +
                             " sample(s); a desired response needs at least 2 to be iterated on");
  }
  if (signal::same_rate(target, rig.sample_rate())) {
    target.set_sample_rate(rig.sample_rate());  // the rig's rate, to the digits of the file's DELTA_T
  } else {
    if (!t.resample) {
      throw std::runtime_error(t.file.string() + ": the target is sampled at " +
                               signal::describe_rates(target, rig.sample_rate(), "the rig's rate") +
                               ", and target.resample = false: resample it, or allow resampling");
    }
    const double from = target.sample_rate();
    target = signal::resample(target, rig.sample_rate());
    p.say(format("target resampled from %g Hz to the rig's %g Hz (Fourier, %lld samples)", from, rig.sample_rate(),
                 static_cast<long long>(target.samples())));
  }
  for (Eigen::Index c = 0; c < target.channels(); ++c) {
    if (!target.channel(c).allFinite()) throw std::runtime_error(t.file.string() + ": channel " + target.info(c).name + " holds NaN or Inf");
  }
  return target;
}

}  // namespace

signal::TimeHistory make_target(CampaignRun& run) {
  const CampaignSpec& spec = run.spec;
  signal::TimeHistory desired;
  if (spec.target.road) {
    RoadSpec road = *spec.target.road;
    road.sample_rate_hz = run.rig.sample_rate();
    run.rig.label_next("target-road");
    desired = run.rig.play(road_drive(road, run.rig.drive_channels()));
    run.progress.say(format("step 5/%d desired response: the rig's answer to %.0f s of road with %d bumps and potholes",
                            campaign_steps, desired.duration(), road.bumps));
  } else {
    desired = load_target(spec.target, run.rig, run.progress);
    run.progress.say(format("step 5/%d desired response: %s, %.1f s", campaign_steps, spec.target.file.c_str(), desired.duration()));
  }
  io::write_rpc3(run.file("desired.rsp"), desired, artifact_options(io::Rpc3TimeType::Response));
  return desired;
}

}  // namespace rigdrive::campaign
