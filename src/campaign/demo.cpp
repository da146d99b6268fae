#include "rigdrive/campaign/demo.hpp"

#include "rigdrive/campaign/campaign.hpp"
#include "rigdrive/io/atomic_file.hpp"

#include <cstdio>

namespace rigdrive::campaign {

std::string demo_campaign_toml(const DemoOptions& o) {
  char text[4096];
  std::snprintf(text, sizeof text, R"(# The demo campaign (`rigdrive demo` writes this file): the default nonlinear trailer on the
# embedded rig, every strategy side by side on the same identification data and target.
# `rigdrive campaign run campaign.toml` runs it again, or resumes it where it stopped.
[campaign]
name = "rigdrive-demo"
directory = "."

[rig]
kind = "offline"
plant = "trailer"

[excitation]
# Flat velocity above 5 Hz keeps the noise inside the servo valves' flow (1 m/s): a flat
# displacement spectrum to 50 Hz at +-25 mm would ask for 4 m/s.
duration_s = %.17g
shape = "velocity"
corner_hz = 5.0
f_low_hz = 0.5
f_high_hz = 50.0
start_level = 0.005
end_level = 0.025
seed = 1

[identification]
kmin = %d
kmax = %d
regularizer = "band"
f_low_hz = 0.5
f_up_hz = 50.0
gamma = 1e-3
holdout = 0.2
frf = true
frf_segment = 2048

[nonlinear]
window = "-6:6:2"
C = 1.0
epsilon = 0.05
points_per_record = %lld
max_points = %lld

[target.road]
duration_s = %.17g

[iteration]
strategies = ["frf-linear", "linear", "predict-correct", "observe-adapt", "observe-adapt-diff"]
max_iterations = %d
tau = %.17g
band_low_hz = 0.5
band_high_hz = 50.0
)",
                o.noise_s, o.kmin, o.kmax, o.svr_points, 6 * o.svr_points, o.target_s, o.iterations, o.tau);
  return text;
}

int run_demo(const DemoOptions& opt, std::ostream& out) {
  namespace fs = std::filesystem;
  fs::create_directories(opt.output_dir);
  const std::string text = demo_campaign_toml(opt);
  CampaignSpec spec = parse_campaign_spec(text, (opt.output_dir / "campaign.toml").string(), fs::absolute(opt.output_dir));
  // The demo always matches its options: a folder from a demo with other options starts over
  // (its plays are moved aside), one from the same options resumes.
  const fs::path kept = opt.output_dir / "campaign.toml";
  const bool other_options = fs::exists(kept) && io::read_file_bytes(kept.string()) != text;
  out << prepare_campaign_directory(spec, /*restart=*/other_options) << "\n";
  const auto rig = make_rig(spec.rig);
  run_campaign(spec, *rig, out);
  return 0;
}

}  // namespace rigdrive::campaign
