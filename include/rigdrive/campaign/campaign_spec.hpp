#pragma once
// A campaign file (TOML; documented example: config/campaign-trailer.toml): everything a drive
// development run needs, from the noise drive to the iterations, so that the same file always
// gives the same campaign and a stopped campaign can resume where it stopped.
//
//   [campaign]        name, directory (relative to the file; default: next to it, named after it)
//   [rig]             kind = "offline" (an in-process plant of rigdrive-sim, as fast as the CPU
//                     allows) with sim_config = "sim-trailer.toml" or plant = "trailer"|"corners";
//                     or kind = "daemon" (the real rig, through rigdrived's control socket);
//                     or kind = "fmu" (a vehicle model exported as an FMI 2.0 co-simulation FMU,
//                     fmu/cosim_player.hpp) with fmu = "vehicle.fmu", inputs, outputs (FMU
//                     variable names; default all Real inputs/outputs), sample_rate_hz (default
//                     1 / the FMU's DefaultExperiment stepSize), steps_per_tick, and
//                     [rig.parameters] name = value, start values of the FMU's parameters;
//                     without inputs (outputs), an excitation (target) file whose channels are
//                     named after the FMU's inputs (outputs) chooses them
//   [excitation]      the noise drive: the keys of `rigdrive excite`, or file = "noise.drv"
//   [identification]  the inverse FIR: kmin, kmax, regularizer, f_low_hz, f_up_hz, gamma
//                     (a number or "auto"), holdout; frf = true adds the FRF baseline
//   [nonlinear]       psi: enabled, window = "first:last:stride", C, epsilon, points_per_record,
//                     max_points
//   [target]          the desired response: file = "desired.rsp" (any rate: resampled to the
//                     rig's unless resample = false), or [target.road] a synthetic road record
//                     that the rig answers (the demo's)
//   [iteration]       strategies, max_iterations, tau, band_low_hz, band_high_hz, weights
//   [forward]         the causal forward FIR H (drive -> response, limits/forward_model.hpp) and
//                     its drive solve, for "predict-correct-forward" and limits.policy =
//                     "optimize": taps (its last lag K), gamma (a number or "auto"), lambda,
//                     difference_order; identified from the same noise play as Hinv
//   [frequency_wls]   strategy "frequency-wls"'s options (control/frequency_wls.hpp): lambda,
//                     power, adapt, trust_first, lambda_min, lambda_max, band_steps_hz; read,
//                     like [forward] and [nonlinear], whether or not the strategy is listed
//   [stretch_newton]  strategy "stretch-newton"'s options (control/stretch_newton.hpp): above_tau,
//                     between, mild_linear, krylov, probe_step, lead_in_s, back_s, ramp_s, settle_s,
//                     horizon_step_s, horizon_lead_s, horizon_tail_s, smooth_s, share, stretches,
//                     first_stretches, gap_s, min_stretch_share, taper_s
//   [limits]          what an iteration's drive beyond an actuator's limits becomes:
//                     policy = "optimize" (default: the limit-respecting drive whose predicted
//                     response is nearest the computed drive's, limits/constrain.hpp, through
//                     [forward]'s model), "clip" (the industry's way) or "refuse" (it does not
//                     play); rig_config = "rigdrive.toml" gives the actuators' limits, needed
//                     except on [rig] kind = "daemon", whose rigdrived says its own. A strategy
//                     whose drive still cannot play (refused, or no drive within the limits)
//                     stops at its best drive, saying why, and the next strategy runs
//   [lcm]             url: each iteration's m_i table is published there (empty: not published)

#include "rigdrive/campaign/road_target.hpp"
#include "rigdrive/config/config_file_error.hpp"
#include "rigdrive/control/frequency_wls.hpp"
#include "rigdrive/control/iteration_gain.hpp"
#include "rigdrive/control/stretch_newton.hpp"
#include "rigdrive/control/regressor.hpp"
#include "rigdrive/fmu/player_setup.hpp"
#include "rigdrive/signal/excitation.hpp"
#include "rigdrive/sysid/regularizer.hpp"

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace rigdrive::campaign {

enum class RigKind { offline, daemon, fmu };

struct RigSpec {
  RigKind kind = RigKind::offline;
  std::filesystem::path sim_config;  // offline: a rigdrive-sim configuration (empty: defaults)
  std::string plant = "trailer";     // offline without sim_config
  std::string socket = "/run/rigdrive/control.sock";  // daemon
  std::filesystem::path fmu;         // fmu: the .fmu file
  fmu::PlayerSetup fmu_setup;        // fmu: channels, rate, communication steps, parameters
  // fmu without inputs (outputs): the noise drive (target) file whose channel names, when all
  // name the FMU's Real inputs (outputs), choose them in the file's order. Set by the reader.
  std::filesystem::path fmu_names_drive, fmu_names_target;
};

struct ExcitationStep {
  std::filesystem::path file;  // an existing noise drive; empty: generate from `spec`
  signal::ExcitationSpec spec;
  // With the actuators' limits known ([limits] rig_config, or the daemon's when the rig is
  // rigdrived), generated noise gets the largest
  // levels within `limit_share` of every actuator's stroke, velocity and acceleration, unless
  // start_level or end_level is given: then the noise must fit the limits as given, or the
  // campaign stops before any play naming the level that would (campaign/noise_sizing.hpp).
  bool levels_given = false;
  double limit_share = 0.8;
};

struct IdentificationStep {
  int kmin = -100;
  int kmax = 200;
  sysid::Regularizer regularizer;
  double gamma = 1e-3;
  bool auto_gamma = false;
  double holdout = 0.2;
  bool frf = true;
  int frf_segment = 2048;
};

struct NonlinearStep {
  bool enabled = true;
  control::RegressorWindow window{.first_lag = -6, .last_lag = 6, .stride = 2};
  double C = 1.0;
  double epsilon = 0.05;
  long long points_per_record = 1000;
  long long max_points = 6000;
  double residual_focus = 0.0;  // share of each record's points where Hinv's residual is largest
  bool select = false;          // C and epsilon chosen by held-out error on D_0 (control/psi_selection.hpp)
};

struct TargetStep {
  std::filesystem::path file;      // a desired response file; empty: the synthetic road
  bool resample = true;            // a file at another rate than the rig's is resampled
  std::optional<RoadSpec> road;    // set when the target is the synthetic road
};

// Strategy keys: "frf-linear", "linear", "predict-correct", "predict-correct-forward" (its
// correction's linear part through the forward model, limits/forward_correction.hpp),
// "observe-adapt", "observe-adapt-diff", "gauss-newton-secant" (damped Gauss-Newton steps through
// the forward model and the plays' secants, control/forward_composite.hpp), "frequency-wls" (the
// whole-record step solved per frequency through the forward model, control/frequency_wls.hpp),
// "stretch-newton" (frequency-wls's steps, with passes through the error's worst stretches on short
// plays of them while max m_i is far above tau, control/stretch_newton.hpp).
// The table of them:
// src/campaign/strategy_table.cpp.
struct IterationStep {
  std::vector<std::string> strategies = {"linear", "observe-adapt"};
  int max_iterations = 10;
  double tau = 0.05;
  double band_low_hz = 0.5;
  double band_high_hz = 50.0;
  std::vector<double> weights;  // per drive channel; empty: 1
  // The iteration gain per response channel, band and time segment (control/iteration_gain.hpp);
  // unset: full steps, one step size for the whole drive.
  std::optional<control::GainSchedule> gain;
  double damage_exponent = 5.0;  // b of the pseudo-damage ratio carried beside m_i
  std::optional<std::pair<double, double>> damage_band;  // damage_band = [low, high]: also needed to converge
};

// The forward model and its drive solve. Unset taps and gamma follow [identification]: K =
// max(20, kmax), the same regularizer, gamma and GCV choice.
struct ForwardStep {
  std::optional<int> taps;       // K: lags 0..K
  std::optional<double> gamma;   // on the normalized problem, with [identification]'s regularizer
  bool auto_gamma = false;       // gamma = "auto": by GCV
  double lambda = 1e-4;          // relative weight of ||D dc||^2 (limits/drive_solve.hpp)
  int difference_order = 1;      // D: 0 (ridge), 1 (velocity), 2 (acceleration)
};

enum class LimitPolicy { refuse, clip, optimize };

// The policy applies where the actuators' limits are known (rig_config, or rigdrived's own);
// without them drives play as computed, and only the rig checks them.
struct LimitsStep {
  LimitPolicy policy = LimitPolicy::optimize;
  std::filesystem::path rig_config;  // the daemon's configuration file, for its [[actuator]] limits
};

LimitPolicy parse_limit_policy(const std::string& name);  // throws std::invalid_argument

struct CampaignSpec {
  std::string name = "campaign";
  std::filesystem::path directory;  // absolute after loading
  std::filesystem::path source;     // the file it came from (empty: built in code)
  std::string source_text;          // its text, kept in the campaign directory
  RigSpec rig;
  ExcitationStep excitation;
  IdentificationStep identification;
  NonlinearStep nonlinear;
  TargetStep target;
  IterationStep iteration;
  ForwardStep forward;
  // Strategy "frequency-wls"'s options, defaults the class's. Its band (f_low_hz, f_high_hz) is
  // [iteration]'s, set where the strategy is made; pad_s is not a key.
  control::FrequencyWlsOptions frequency_wls;
  // Strategy "stretch-newton"'s options, defaults the class's; its tau is [iteration]'s.
  control::StretchNewtonOptions stretch_newton;
  LimitsStep limits;
  std::string lcm_url;
};

const std::vector<std::string>& strategy_keys();

// Throws config::ConfigFileError naming the file, the line and the key of the first problem.
CampaignSpec load_campaign_spec(const std::filesystem::path& path);
// `origin` names the text in messages; relative paths in it are resolved against `base_dir`.
CampaignSpec parse_campaign_spec(const std::string& toml_text, const std::string& origin,
                                 const std::filesystem::path& base_dir);

}  // namespace rigdrive::campaign
