#pragma once
// The main job of the README: a whole campaign against the default nonlinear trailer on the
// embedded (in-process) rig, from the noise drive to the final drives, with every strategy on
// the same identification data and the same desired response:
//   1. excite: band-limited noise, 0.5 -> 2.5 cm ramp (noise.drv)
//   2. play it, record the response (noise.rsp)
//   3. identify Hinv: the regularized time-domain inverse FIR (hinv.mat), and the FRF baseline
//   4. train psi_0 on the residuals of Hinv (D_0)
//   5. the desired response: a road with bumps and potholes that lift the tires (desired.rsp)
//   6. iterate: FRF linear, time-domain linear, predict-correct, observe-adapt, side by side
//   7. keep the final drives and responses (drive_<strategy>.drv, response_<strategy>.rsp), the
//      m_i table (iterations.csv) and a report (report.html) with the impulse responses, desired
//      vs achieved time histories and PSDs, and m_i per iteration.

#include <filesystem>
#include <string>
#include <ostream>

namespace rigdrive::campaign {

struct DemoOptions {
  std::filesystem::path output_dir = "rigdrive-demo";
  double noise_s = 180.0;
  double target_s = 60.0;
  int iterations = 10;
  int kmin = -100, kmax = 200;
  double tau = 0.05;
  long long svr_points = 1000;  // observations per played record for psi (training time grows ~ quadratically)
};

// The demo as a campaign file (campaign_spec.hpp), written to the output folder as campaign.toml.
std::string demo_campaign_toml(const DemoOptions& options);

// Runs the demo campaign (campaign.hpp) in options.output_dir, printing progress and the m_i
// table to `out`; a folder holding a stopped demo with the same options resumes, one from other
// options starts over with its plays moved aside. Returns 0 when it completed.
int run_demo(const DemoOptions& options, std::ostream& out);

}  // namespace rigdrive::campaign
