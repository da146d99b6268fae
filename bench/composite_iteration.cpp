// The benchmark that decides whether the composite model earns its place (issue 16): on targets a
// known drive reproduces exactly (the nonlinear plant's answer to a rough road that lifts the
// tires and reaches the bump stops), so any stall is the method's, not the plant's, every
// strategy iterates from the same identification, and the m_i table, the iterations to tau, the
// computation between plays, the drive's drift below the control band and where in time the
// error lives are printed side by side.
//
//   bench_composite_iteration [key=value ...]
//     cases=trailer,corners,demo   trailer: the paper's 2x2 rig on the rough road;
//                                  corners: 4 actuators, 8 responses on a rough road;
//                                  demo: the demo's mild road (the no-regression case)
//     road_seed=11               every case's road drawn with this seed (RoadSpec::seed): other
//                                seeds give roads the settings were not chosen on
//     symmetric_damping=0 no_stops=0 no_saturation=0   the trailer with those nonlinearities
//                                removed (trailer_variant; all three: only the liftoff left)
//     iterations=10 tau=0.05 noise_s=180 target_s=60 strategies=linear-full,linear,pc,pcf,oad
//                                  (an entry may carry keys for itself: oracle-rig@event:probe_lead_s=2)
//                                  (fwls: the campaign's "frequency-wls", the step solved per
//                                  frequency through H (control/frequency_wls.hpp), with its
//                                  defaults unless fwls_lambda (the ridge's start), fwls_p,
//                                  fwls_adapt=0/1 (lambda per play by actual / promised decrease,
//                                  within fwls_lambda_min, fwls_lambda_max;
//                                  fwls_trust_first=0/1: the test on the first drive's play too), fwls_bands=12+25
//                                  (the k-th proposal fits the error up to that edge only) are
//                                  given; verbose=1 prints each trust test)
//                                  (stretch-newton: the campaign's "stretch-newton"
//                                  (control/stretch_newton.hpp) through control::iterate, fwls on
//                                  the whole record, its defaults unless event_above_tau,
//                                  event_between, event_step_s, event_lead_s, event_tail_s,
//                                  event_smooth_s, event_share, probe_back_s, probe_lead_s,
//                                  probe_ramp_s, probe_settle_s, oracle_krylov, probe_step are
//                                  given (and event_stretches, event_first_stretches, event_gap_s,
//                                  event_stretch_share); sn_mild_linear=1, sn_own_steps=1, sn_retry=1
//                                  its switches;
//                                  sn_noise=0: noise of that share of each channel's rms on its
//                                  short plays)
//                                  (also oa, gn, gn-secant, gn-linear; gn-gated: H gated by the
//                                  tires' contact along the best drive, read from a plant copy;
//                                  and oracle: Newton-Krylov with the plant's own Jacobian; both
//                                  diagnostics; gn-strut: H switched per sample by each strut's
//                                  state (compression, rebound, a stop) estimated from the
//                                  spindle accelerations, strut_taps=100 strut_hp_hz=1
//                                  strut_bump=0.05 strut_rebound=0.07 strut_stops=1 strut_switch=1
//                                  strut_ridge=1e-3 (the per-state FIRs' ridge; on H's residual)
//                                  (0: unswitched, the control); gn-strut-gated: and gated by
//                                  contact as gn-gated; oracle_krylov=20 oracle_step=1e-4 oracle_scale=1,
//                                  the share of each Newton step taken; oracle-rig: the same, but in
//                                  @event's stretch stages J v from short plays of the stretch as a
//                                  rig would make them (short_play.hpp), the error counted from
//                                  probe_back_s=0.5 before the first horizon: probe_lead_s=1 of drive
//                                  before it, ramped in from rest over probe_ramp_s=0.25, a step of
//                                  probe_step=0.01 of the drive's rms there, probe_central=0,
//                                  probe_noise=0 (a share of each channel's rms); on the whole
//                                  record the plain oracle's full plays, or with
//                                  probe_whole=gn-secant (gn-linear, linear-full, fwls with its
//                                  fwls_* keys) that strategy's steps);
//                                  probe_stage_by_short=1: the stretch stages' proposals judged by
//                                  short plays of the window too (staged_iterate), a full play only
//                                  for the drive a stretch pass leaves and the whole-record stages:
//                                  the table's iterations then count full plays only;
//                                  probe_pass_play=0: that drive not played either, its response
//                                  estimated by a short play of the last window probe_settle_s=2 longer
//                                  (probe_pass_check=1: and played in full, uncounted, a diagnostic);
//                                  probe_pass_guard=1: a pass that estimate puts above its start refused
//                                  gn-local: as oracle-rig (run as gn-local@event with
//                                  probe_stage_by_short=1 probe_whole=gn-secant), but the stretch's
//                                  tangent from H plus an SVR trained on the pass's short plays of the
//                                  stretch (local_tangent.hpp): local_perturb=4 random short plays per
//                                  stage of local_step=0.03 of the drive's rms there, local_svr=1 (0: H
//                                  alone, the control), local_window=gn_window local_C=1 local_eps=0.01
//                                  local_gamma=0 local_points=3000 local_lambda=gn_lambda local_cg=100,
//                                  local_time_s=0 (> 0: time as one more input, the kernel's length in
//                                  time; local_phi_len=0.3 its length in the drive's window),
//                                  local_check=3 directions of the uncounted tangent check per stage,
//                                  local_check_gn=1 also H plus gn's g trained on the noise run
//     probe_check=1 probe_check_leads=0.5,1,2   short plays of the first drive's worst stretch
//                                against the full play (response and finite difference there)
//                                <strategy>@horizon, @soft, @homotopy: the strategy asked in stages
//                                (staged_iteration.hpp): the error counted up to T_k only,
//                                horizon_first_s=horizon_grow_s=target_s/5 (grow 0: a fixed
//                                horizon, a diagnostic; horizon_list=T1,T2,..: T_k listed, then the
//                                whole record; soft: beyond T_k
//                                weighted by exp(-(t - T_k)/horizon_decay_s), 2 s); or aimed at
//                                y0 + lambda_k (y* - y0), homotopy=0.25,0.5,0.75,1 per proposal
//                                @event: the same event by event from the measured error alone
//                                (event_horizon_stages): event_plain=0 whole-record proposals, then
//                                the worst stretch of the error stepped through, horizons every
//                                event_step_s=0.2 from its start - event_lead_s=0.1 to its end +
//                                event_tail_s=1 (event_smooth_s=0.25, event_share=0.1 find its
//                                ends), then event_between=4 whole-record proposals, and again;
//                                event_min_share=0: a pass stepped only when its stretch holds at
//                                least that share of the error energy, event_above_tau=0: and only
//                                while the max m_i is above that many times tau (else event_between more);
//                                event_stretches=1: the k worst disjoint stretches a pass, each
//                                stepped through in time order (multi_event_stages.hpp), at least
//                                event_gap_s=3 apart; event_worst_channel=1: picked by the error of
//                                the channel with the max m_i only; event_max_s=0 (> 0: each
//                                stretch cut to at most that long about its peak), event_horizons=0
//                                (> 0: that many a stretch, evenly up to its end + event_tail_s,
//                                instead of one every event_step_s), event_repeat=1 (each horizon
//                                proposed that many times in a row), event_stretch_share=0 (a
//                                stretch with less of the error energy left out of the pass),
//                                event_first_stretches=0 (> 0: the first pass over that many only)
//                                @march: time-marching (march_stages.hpp): windows of
//                                march_window_s=1 every march_hop_s (= the window) in time order,
//                                each iterated on short plays only (march_lead_s=1 of lead-in before
//                                the drive's changed part, march_back_s=0.5 before the window; the
//                                error rising over march_overlap_s=0.2 before it), at most
//                                march_proposals=3 a window (march_stall=0.02), a full play per pass;
//                                oracle-rig@march: the paired cheap step (probe_whole=gn-secant,
//                                gn-linear, linear-full), then up to march_escalate=2 Newton-Krylov
//                                proposals in a window it leaves above march_escalate_above=0.1
//                                (march_escalate_step_s > 0: instead one per horizon, the window's
//                                end stepped from its start by this much)
//     channels=0                 1: every m_i on each progress line (the max's channel always)
//     corners_linear=0 corners_symmetric_damping=0 corners_no_stops=0 corners_no_saturation=0
//                                the corners rig with its nonlinearities off (linear: all of them)
//     events=0 event_before_s=0.2 event_after_s=0.6   1: the best drive's error split by the
//                                road's bumps/potholes and the target's flights (event_residual.hpp)
//     dump_window=from,to dump_stride=2   the best drive's samples there beside the known and first ones
//     gn_lambda=1e-3 gn_order=0 gn_cg=60 gn_window=-24,0,3 gn_focus=0.5 gn_noise=1 gn_secants=6 gn_svr_secants=0 gn_segment_s=0 gn_gain=0
//                                Gauss-Newton through the forward composite model: LM damping
//                                (on du or, order 1, its differences),
//                                CG iterations, the residual SVR's drive lags and focus, the noise
//                                run in its data, secants kept (gn-secant; gn_svr_secants: gn) and
//                                their segment (0: the whole record), the
//                                gain schedule (0: full steps)
//     gain=0.7 bands=4,12 segment_s=0.5   the per-channel, per-band iteration gain (control/iteration_gain.hpp)
//     truth_band=0               1: the known drive band-passed to the correction band (0.5-50 Hz)
//     band_high_hz=50            the correction band's top edge (the known drive's band stays 50 Hz)
//     levels=0.6,0.8,1 level_plays=3,2   continuation in level (see continuation()), any strategy
//     flight_drop=0 flight_hold=0 flight_ramp_s=0.02   flight clearance (FlightClearance, with the
//                                known drive's flight map: a diagnostic): pads lowered [m] in the
//                                target's flights; hold=1 keeps the corrections out of them
//     event_iterations=0 event_floor=0.2   contact-aware weights (EventWeights, the known drive's
//                                flight map): the error near the target's flights weighted by
//                                the floor in the first proposals
//     start_low_hz=0 start_high_hz=0   the start's difference from the known drive kept only
//                                below (above) this frequency, both: between them; which band
//                                of the first drive holds the basin
//     first_from=                pc: every strategy starts from predict-correct's first drive
//                                (the composite inverse's), then iterates its own way
//                                lift: from the drive solved through the lift model
//                                (lift_model.hpp: H plus a liftoff branch per tire, from the
//                                noise run): lift_deltas=0.005,...,0.03 [m] the static
//                                deflections tried, lift_steps=20 lift_cg=60 lift_lambda=1e-3
//                                its Levenberg-Marquardt steps on the model; lift_spindle=model
//                                (the spindle's motion as H predicts it) or target (as the record
//                                says: the noise run's to fit, the target's to solve);
//                                lift_servo_hz=0: the pads lag their setpoints (a first-order
//                                servo loop, 30 Hz on the simulated rigs; 0: no lag); lift_explain=1:
//                                which nonlinearity keeps it from explaining the target
//                                (explain_target, a diagnostic on plant variants)
//     start_window=from,to start_window_out=0   the first drive wrong only inside [from, to] s (the
//                                known drive elsewhere; out=1: only outside it): one event's basin
//     flight_floor=0             > 0 [m]: where a tire flies under the best drive, each proposal's
//                                pad kept at or above the first drive minus this (FlightFloor)
//     start=1                    every strategy's first drive moved to known + start x (own - known):
//                                0 starts at the known drive (the basin test; see StartBetween)
//     C=1 eps=0.05 points=1000   psi's SVR and its points per record
//     select=0                   1: psi's C and epsilon chosen by held-out error (psi_selection.hpp)
//     window=-6,6,2 focus=0      psi's regressor lags (first,last,stride) and the share of its
//                                points taken where Hinv's residual is largest
#include "basin_probes.hpp"
#include "bench_args.hpp"
#include "contact_map.hpp"
#include "event_residual.hpp"
#include "lift_model.hpp"
#include "local_tangent.hpp"
#include "march_stages.hpp"
#include "multi_event_stages.hpp"
#include "staged_iteration.hpp"
#include "strut_schedule.hpp"

#include "rigdrive/campaign/offline_rig.hpp"
#include "rigdrive/campaign/road_target.hpp"
#include "rigdrive/control/forward_composite.hpp"
#include "rigdrive/control/frequency_wls.hpp"
#include "rigdrive/control/strategies.hpp"
#include "rigdrive/control/stretch_newton.hpp"
#include "rigdrive/limits/forward_correction.hpp"
#include "rigdrive/limits/forward_model.hpp"
#include "rigdrive/signal/excitation.hpp"
#include "rigdrive/signal/filter.hpp"
#include "rigdrive/signal/metrics.hpp"
#include "rigdrive/sim/corners.hpp"
#include "rigdrive/sim/trailer.hpp"
#include "rigdrive/sysid/identify.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <optional>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

using namespace rigdrive;

namespace {

using bench::Args;
using namespace bench;

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream in(s);
  for (std::string item; std::getline(in, item, ',');) {
    if (!item.empty()) out.push_back(item);
  }
  return out;
}

struct Case {
  std::string name;
  std::function<std::unique_ptr<sim::Plant>()> plant;
  campaign::RoadSpec road;
  double noise_level;  // +-3 sigma at the end of the noise ramp [m]
  int kmin, kmax;      // Hinv's lags (H: 0..kmax)
  double gamma;        // regularization on the normalized problem
  // Band for the trailer; ridge for the corners rig, whose four body accelerations span only
  // three rigid-body motions, so a band penalty leaves the pass band singular.
  sysid::RegularizerKind regularizer;
};


// Share of the error energy in the samples within `margin` of a liftoff, against the share of time.
void print_error_location(const std::string& label, const signal::TimeHistory& desired, const signal::TimeHistory& response,
                          const std::vector<bool>& off, double fs) {
  const Eigen::MatrixXd e = desired.data() - response.data();
  const auto margin = static_cast<Eigen::Index>(0.03 * fs);
  std::vector<bool> near(off.size(), false);
  for (Eigen::Index t = 0; t < static_cast<Eigen::Index>(off.size()); ++t) {
    if (!off[static_cast<std::size_t>(t)]) continue;
    for (Eigen::Index u = std::max<Eigen::Index>(0, t - margin); u < std::min<Eigen::Index>(e.rows(), t + margin + 1); ++u) {
      near[static_cast<std::size_t>(u)] = true;
    }
  }
  double total = 0, in = 0;
  Eigen::Index n_in = 0;
  for (Eigen::Index t = 0; t < e.rows(); ++t) {
    const double s = e.row(t).squaredNorm();
    total += s;
    if (near[static_cast<std::size_t>(t)]) {
      in += s;
      ++n_in;
    }
  }
  std::printf("    %-20s error energy within 30 ms of a liftoff: %5.1f %% (in %4.1f %% of the time)", label.c_str(),
              total > 0 ? 100.0 * in / total : 0.0, 100.0 * static_cast<double>(n_in) / static_cast<double>(e.rows()));
  // And by band: the share of the error energy below 4 Hz, 4-12 Hz, above 12 Hz.
  double parts[3];
  const signal::BandPass bands[3] = {{0.0, 4.0, 1.0}, {4.0, 12.0, 1.0}, {12.0, 0.0, 1.0}};
  double sum = 0;
  for (int b = 0; b < 3; ++b) {
    parts[b] = signal::band_pass(e, fs, bands[b]).squaredNorm();
    sum += parts[b];
  }
  std::printf("; by band <4 / 4-12 / >12 Hz: %.0f / %.0f / %.0f %%\n", 100 * parts[0] / sum, 100 * parts[1] / sum, 100 * parts[2] / sum);
  // Per channel: m_i, its share above 12 Hz and within 30 ms of a liftoff. One channel far above
  // the rest is a trade between channels; all of them near the max is not.
  const Eigen::VectorXd m = signal::rms_error_ratio(desired, response);
  const Eigen::MatrixXd high = signal::band_pass(e, fs, bands[2]);
  // Above the correction band's top edge (50 Hz) no drive change acts directly.
  const Eigen::MatrixXd above = signal::band_pass(e, fs, {50.0, 0.0, 1.0});
  const Eigen::MatrixXd mid = signal::band_pass(e, fs, {25.0, 50.0, 1.0});
  std::printf("    %-20s error energy 25-50 Hz %.0f %%, above 50 Hz %.0f %%\n", "", 100 * mid.squaredNorm() / sum,
              100 * above.squaredNorm() / sum);
  std::printf("    %-20s per channel m_i (>12 Hz share, near-liftoff share):", "");
  for (Eigen::Index ch = 0; ch < e.cols(); ++ch) {
    double near_ch = 0;
    for (Eigen::Index t = 0; t < e.rows(); ++t) near_ch += near[static_cast<std::size_t>(t)] ? e(t, ch) * e(t, ch) : 0.0;
    const double all = e.col(ch).squaredNorm();
    std::printf(" %s %.4f (%.0f/%.0f %%)", desired.info(ch).name.c_str(), m[ch], all > 0 ? 100 * high.col(ch).squaredNorm() / all : 0.0,
                all > 0 ? 100 * near_ch / all : 0.0);
  }
  std::printf("\n");
}

// The channel holding max m_i in a step, and (all=true) every m_i: does the max move between
// channels from play to play (a least-squares trade), or stay on one?
std::string worst_channel(const signal::TimeHistory& desired, const control::IterationStep& st, bool all) {
  Eigen::Index worst = 0;
  const double top = st.error_ratio.maxCoeff(&worst);
  char buf[64];
  std::snprintf(buf, sizeof buf, "  max on %s", desired.info(worst).name.c_str());
  std::string out = buf;
  if (all) {
    out += " m_i";
    for (Eigen::Index ch = 0; ch < st.error_ratio.size(); ++ch) {
      std::snprintf(buf, sizeof buf, " %.4f%s", st.error_ratio[ch], st.error_ratio[ch] == top ? "<" : "");
      out += buf;
    }
  }
  return out;
}

// Do the best drive's liftoffs fall where the target's do? Samples with a tire off in the target,
// in the drive's response, and in one but not the other.
void print_liftoff_match(const char* which, sim::Plant& plant, const signal::TimeHistory& drive, const std::vector<bool>& target_off) {
  const std::vector<bool> off = liftoff_samples(plant, drive);
  long in_target = 0, in_drive = 0, differ = 0;
  for (std::size_t t = 0; t < off.size(); ++t) {
    in_target += target_off[t] ? 1 : 0;
    in_drive += off[t] ? 1 : 0;
    differ += off[t] != target_off[t] ? 1 : 0;
  }
  std::printf("    %-20s liftoff samples: target %ld, %s %ld, in one only %ld (%.0f %% of the target's)\n", "", in_target, which, in_drive,
              differ, in_target > 0 ? 100.0 * static_cast<double>(differ) / static_cast<double>(in_target) : 0.0);
}

// Where a drive differs from the known one: its mean offset (u - u*) over the samples where the
// target has a tire off its pad, and over the rest, per drive channel [mm]. A drive whose pads sit
// high in the target's flights keeps the tires on them.
void print_flight_offset(const std::string& label, const signal::TimeHistory& drive, const signal::TimeHistory& known,
                         const std::vector<bool>& target_off) {
  std::printf("    %-20s mean u - u* [mm] in the target's flights / elsewhere:", label.c_str());
  for (Eigen::Index ch = 0; ch < drive.channels(); ++ch) {
    double in = 0, out = 0;
    long n_in = 0, n_out = 0;
    for (Eigen::Index t = 0; t < drive.samples(); ++t) {
      const double d = drive(t, ch) - known(t, ch);
      if (target_off[static_cast<std::size_t>(t)]) {
        in += d;
        ++n_in;
      } else {
        out += d;
        ++n_out;
      }
    }
    std::printf("  %+.2f / %+.2f", n_in ? 1e3 * in / static_cast<double>(n_in) : 0.0, n_out ? 1e3 * out / static_cast<double>(n_out) : 0.0);
  }
  std::printf("\n");
}

// RMS of the drive below the control band's low edge, per channel: a drive that walks away shows here.
double drift(const signal::TimeHistory& drive, double below_hz) {
  const Eigen::MatrixXd low = signal::band_pass(drive.data(), drive.sample_rate(), {0.0, below_hz, 0.2});
  return std::sqrt(low.squaredNorm() / static_cast<double>(low.size()));
}


// The trailer with some of its nonlinearities removed (diagnostics of where the basin comes from):
// the mean of rebound and compression damping, the stops out of reach, the servo without flow
// saturation or stroke limits. The tires' liftoff always stays.
sim::TrailerParams trailer_variant(bool symmetric_damping, bool no_stops, bool no_saturation) {
  sim::TrailerParams p;
  if (symmetric_damping) {
    p.suspension.damping_compression = p.suspension.damping_rebound = 0.5 * (p.suspension.damping_compression + p.suspension.damping_rebound);
  }
  if (no_stops) p.suspension.bump_clearance = p.suspension.rebound_clearance = 10.0;
  if (no_saturation) {
    p.servo.max_velocity = 1e3;
    p.servo.stroke_limit = 10.0;
  }
  return p;
}

// lift_explain=1 (trailer): which of the plant's nonlinearities keeps a forward model from
// explaining the target at the known drive. The same noise and known drive on the plant with
// one nonlinearity or more removed; H and the lift model identified on each from its own noise
// run; max m_i of their prediction at the band-passed known drive against that plant's target.
void explain_target(const signal::TimeHistory& n, const signal::TimeHistory& truth, const Eigen::MatrixXd& banded,
                    const limits::ForwardOptions& fo, const std::vector<double>& deltas, bool from_response,
                    double servo_hz) {
  struct Variant {
    const char* name;
    bool symmetric_damping, no_stops, no_saturation, linear = false;
  };
  const Variant variants[] = {{"as it is", false, false, false},
                              {"symmetric damping", true, false, false},
                              {"no bump/rebound stops", false, true, false},
                              {"no servo saturation", false, false, true},
                              {"tire liftoff only", true, true, true},
                              {"linear", true, true, true, true}};
  for (const auto& v : variants) {
    sim::TrailerParams p = trailer_variant(v.symmetric_damping, v.no_stops, v.no_saturation);
    p.linear = v.linear;
    campaign::OfflineRig rig(std::make_unique<sim::TrailerAxle>(p));
    const signal::TimeHistory r = rig.play(n);
    const signal::TimeHistory a = rig.play(truth);
    const limits::ForwardModel h = limits::identify_forward_fir(n, r, fo).model;
    const LiftModel lift(n, r, h, fo, deltas, from_response, servo_hz);
    const Eigen::MatrixXd z = lift.spindle(a.data());
    long off = 0;
    for (bool b : liftoff_samples(rig.plant(), truth)) off += b ? 1 : 0;
    std::printf("  explain: %-22s tires off %4.1f %%; the known drive through H: max m_i %.4f, through the lift model (delta %.0f mm) %.4f\n",
                v.name, 100.0 * static_cast<double>(off) / static_cast<double>(truth.samples()),
                signal::rms_error_ratio(a.data(), h.apply(banded)).maxCoeff(), 1e3 * lift.delta(),
                signal::rms_error_ratio(a.data(), lift.predict(banded, from_response ? &z : nullptr)).maxCoeff());
  }
}

struct Row {
  std::string name;
  control::IterationResult result;
  double first_drift = 0, last_drift = 0;
  double first_distance = 0, best_distance = 0;  // |u - known drive| / |linear first drive - known drive|
  std::vector<ShortPlayCount> shorts;  // staged rows with an oracle: short plays up to each full play
  bool by_short = false;               // stretch stages judged by short plays (probe_stage_by_short)
};


void run_case(const Case& c, const Args& case_args) {
  Args args = case_args;  // each strategy entry may override keys for itself (strategies=)
  const auto t0 = std::chrono::steady_clock::now();
  auto secs = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
  campaign::OfflineRig rig(c.plant());
  const double fs = rig.sample_rate();
  std::printf("\n=== case %s: %s\n", c.name.c_str(), rig.describe().c_str());

  signal::ExcitationSpec noise;
  noise.channels = rig.drive_channels();
  noise.duration_s = args.num("noise_s", 180.0);
  noise.start_level = 0.2 * c.noise_level;
  noise.end_level = c.noise_level;
  noise.shape = signal::ExcitationShape::FlatVelocity;
  noise.corner_hz = 5.0;
  noise.seed = 1;
  const signal::TimeHistory n = signal::generate_excitation(noise);
  const signal::TimeHistory r = rig.play(n);

  campaign::RoadSpec road = c.road;
  road.duration_s = args.num("target_s", road.duration_s);
  signal::TimeHistory truth = campaign::road_drive(road, rig.drive_channels());
  // truth_band=1: the known drive band-passed to the correction band first, so that a drive
  // with m = 0 exists inside the band the iteration may change.
  if (args.num("truth_band", 0) > 0) truth.data() = signal::band_pass(truth.data(), fs, {.f_low_hz = 0.5, .f_high_hz = 50.0, .transition_hz = 0.5});
  const signal::TimeHistory a = rig.play(truth);
  const std::vector<bool> off = liftoff_samples(rig.plant(), truth);
  long off_count = 0;
  for (bool b : off) off_count += b ? 1 : 0;
  std::printf("target: the plant's answer to %.0f s of road (roughness %g, %d bumps of %g m, seed %llu); tires off in %.1f %% of the samples\n",
              a.duration(), road.roughness_level, road.bumps, road.bump_height, static_cast<unsigned long long>(road.seed), 100.0 * static_cast<double>(off_count) / static_cast<double>(off.size()));
  for (Eigen::Index ch = 0; ch < a.channels(); ++ch) {
    std::vector<double> in, out;
    for (Eigen::Index t = 0; t < a.samples(); ++t) (off[static_cast<std::size_t>(t)] ? in : out).push_back(a(t, ch));
    std::sort(in.begin(), in.end());
    std::sort(out.begin(), out.end());
    auto q = [](const std::vector<double>& v, double p) { return v.empty() ? 0.0 : v[static_cast<std::size_t>(p * static_cast<double>(v.size() - 1))]; };
    std::printf("  %-14s target in flights: 10/50/90 %% %.1f / %.1f / %.1f; elsewhere 1/10/50 %% %.1f / %.1f / %.1f\n", a.info(ch).name.c_str(),
                q(in, 0.1), q(in, 0.5), q(in, 0.9), q(out, 0.01), q(out, 0.1), q(out, 0.5));
  }
  std::printf("noise: %.0f s, flat velocity, +-%g m rising to +-%g m\n", n.duration(), noise.start_level, noise.end_level);
  for (Eigen::Index ch = 0; ch < a.channels(); ++ch) {
    std::printf("  %-14s target rms %8.3f  noise response rms %8.3f\n", a.info(ch).name.c_str(), signal::rms(a)[ch], signal::rms(r)[ch]);
  }

  sysid::IdentifyOptions id;
  id.kmin = c.kmin;
  id.kmax = c.kmax;
  id.holdout_fraction = 0.2;
  id.regularizer.kind = c.regularizer;
  id.regularizer.f_low_hz = 0.5;
  id.regularizer.f_up_hz = 50.0;
  id.gamma = args.num("gamma", c.gamma);
  const auto ident = sysid::identify_inverse_fir(n, r, id);
  limits::ForwardOptions fo;
  fo.max_lag = id.kmax;
  fo.regularizer = id.regularizer;
  fo.gamma = id.gamma;
  const limits::ForwardModel forward = limits::identify_forward_fir(n, r, fo).model;
  std::printf("identified Hinv (k = %d..%d, gamma %g, rcond %.2g, held-out max drive error ratio %.4f) and H (k = 0..%d)  [%.1f s]\n",
              id.kmin, id.kmax, ident.fit.gamma, ident.fit.reciprocal_condition,
              ident.fit.holdout_error_ratio.size() ? ident.fit.holdout_error_ratio.maxCoeff() : 0.0, fo.max_lag, secs());

  control::NonlinearOptions nl;
  nl.svr.C = args.num("C", 1.0);
  nl.svr.epsilon = args.num("eps", 0.05);
  {
    const auto w = split(args.text("window", "-6,6,2"));
    nl.window = {.first_lag = std::atoi(w.at(0).c_str()), .last_lag = std::atoi(w.at(1).c_str()), .stride = std::atoi(w.at(2).c_str())};
  }
  nl.residual_focus = args.num("focus", 0.0);
  nl.points_per_record = static_cast<Eigen::Index>(args.num("points", 1000));
  nl.max_points = 6 * nl.points_per_record;
  nl.select.enabled = args.num("select", 0) > 0;
  control::TrainingSet d0(nl);
  d0.add_record(ident.model, n, r, true);
  control::CompositeInverse composite(ident.model);
  composite.set_nonlinear(d0.train());
  std::printf("psi_0: %lld points, %lld support vectors  [%.1f s]\n", static_cast<long long>(d0.size()),
              static_cast<long long>(d0.last_report().support_vectors), secs());
  if (d0.selection()) std::printf("psi_0: %s\n", d0.selection()->describe().c_str());

  control::IterationOptions it;
  it.max_iterations = static_cast<int>(args.num("iterations", 10));
  it.tau = args.num("tau", 0.05);
  it.correction_band = {.f_low_hz = 0.5, .f_high_hz = args.num("band_high_hz", 50.0), .transition_hz = 0.5};
  {
    // The floor the correction band leaves: every drive is the first one band-passed plus
    // band-passed corrections, so the known drive itself is reachable only as far as its
    // band-passed version reproduces the target.
    signal::TimeHistory banded = truth;
    banded.data() = signal::band_pass(truth.data(), fs, it.correction_band);
    std::printf("the known drive band-passed to %g-%g Hz reproduces the target to max m_i %.4f\n", it.correction_band.f_low_hz,
                it.correction_band.f_high_hz, signal::rms_error_ratio(a, rig.play(banded)).maxCoeff());
  }
  control::GainSchedule gain;
  gain.initial = args.num("gain", 0.7);
  for (const auto& e : split(args.text("bands", "4,12"))) gain.band_edges_hz.push_back(std::atof(e.c_str()));
  gain.segment_s = args.num("segment_s", 0.5);

  // The distance of a drive to the known one, in units of the linear first drive's distance.
  signal::TimeHistory linear_first = ident.model.apply(a);
  linear_first.data() = signal::band_pass(linear_first.data(), fs, it.correction_band);
  const double linear_distance = (linear_first.data() - truth.data()).norm();

  // probe_check=1: how well short plays of the first drive's worst stretch reproduce the full
  // play there (short_play.hpp), at the linear first drive and the known one, along the linear
  // correction Hinv (y* - y) masked to the stretch.
  if (args.num("probe_check", 0) > 0) {
    const signal::TimeHistory y1 = rig.play(linear_first);
    const auto [from, to] = worst_stretch(a, y1, args.num("event_smooth_s", 0.25), args.num("event_share", 0.1));
    signal::TimeHistory e1 = a;
    e1.data() -= y1.data();
    std::vector<double> leads;
    for (const auto& l : split(args.text("probe_check_leads", "0.5,1,2"))) leads.push_back(std::atof(l.c_str()));
    const char* names[] = {"first drive", "known drive"};
    const signal::TimeHistory* drives[] = {&linear_first, &truth};
    print_short_play_check(rig, a, names, drives, 2, ident.model.apply(e1).data(), from, to, leads.data(), static_cast<int>(leads.size()),
                           args.num("probe_ramp_s", 0.25), args.num("probe_step", 0.01));
    std::printf("  [%.1f s]\n", secs());
  }

  // first_from=lift: the forward model with the tires' liftoff (lift_model.hpp), from the noise run.
  std::shared_ptr<const LiftModel> lift;
  if (const std::string from = args.text("first_from", ""); !from.empty() && from != "pc" && from != "lift") {
    std::fprintf(stderr, "bench_composite_iteration: first_from=%s is neither pc nor lift\n", from.c_str());
    std::exit(2);
  }
  if (args.text("first_from", "") == "lift") {
    const std::string spindle = args.text("lift_spindle", "model");
    if (spindle != "model" && spindle != "target") {
      std::fprintf(stderr, "bench_composite_iteration: lift_spindle=%s is neither model nor target\n", spindle.c_str());
      std::exit(2);
    }
    std::vector<double> deltas;
    for (const auto& d : split(args.text("lift_deltas", "0.005,0.01,0.015,0.02,0.025,0.03"))) {
      deltas.push_back(std::atof(d.c_str()));
      if (!(deltas.back() > 0)) {
        std::fprintf(stderr, "bench_composite_iteration: lift_deltas value '%s' is not a positive length [m]\n", d.c_str());
        std::exit(2);
      }
    }
    long noise_off = 0;
    for (bool b : liftoff_samples(rig.plant(), n)) noise_off += b ? 1 : 0;
    std::printf("lift model (the noise run's tires were off in %.2f %% of its samples, read from the plant):\n",
                100.0 * static_cast<double>(noise_off) / static_cast<double>(n.samples()));
    lift = std::make_shared<const LiftModel>(n, r, forward, fo, deltas, spindle == "target",
                                            args.num("lift_servo_hz", 0));
    // Diagnostic: how well each model explains the target from the known drive (band-passed, as
    // every drive is).
    const Eigen::MatrixXd banded = signal::band_pass(truth.data(), fs, it.correction_band);
    const Eigen::MatrixXd target_spindle = lift->spindle(a.data());
    std::printf("  lift model: delta %.1f mm; the known drive through H: max m_i %.4f, through the lift model %.4f  [%.1f s]\n",
                1e3 * lift->delta(), signal::rms_error_ratio(a.data(), lift->predict_linear(banded)).maxCoeff(),
                signal::rms_error_ratio(a.data(), lift->predict(banded, lift->from_response() ? &target_spindle : nullptr)).maxCoeff(), secs());
    {  // The tangent's transpose is its adjoint: <J x, w> = <x, J^T w> for random x, w.
      const LiftModel::Tangent J(*lift, banded, lift->from_response() ? &target_spindle : nullptr);
      const Eigen::MatrixXd x = Eigen::MatrixXd::Random(banded.rows(), banded.cols()), w = Eigen::MatrixXd::Random(a.samples(), a.channels());
      const double left = J.apply(x).cwiseProduct(w).sum(), right = x.cwiseProduct(J.apply_transpose(w)).sum();
      // And the slope: J du against a finite difference of the model along a smooth du.
      const Eigen::MatrixXd* z = lift->from_response() ? &target_spindle : nullptr;
      const Eigen::MatrixXd du = 1e-6 * signal::band_pass(x, fs, it.correction_band);
      const Eigen::MatrixXd fd = lift->predict(banded + du, z) - lift->predict(banded, z);
      std::printf("  lift model: tangent adjoint check, |<Jx,w> - <x,J^T w>| / |<Jx,w>| = %.2g; |J du - finite difference| / |J du| = %.2g\n",
                  std::abs(left - right) / std::abs(left), (J.apply(du) - fd).norm() / J.apply(du).norm());
    }
    if (args.num("lift_explain", 0) > 0 && c.name == "trailer") explain_target(n, truth, banded, fo, deltas, lift->from_response(), args.num("lift_servo_hz", 0));
    {
      const Eigen::MatrixXd eh = a.data() - lift->predict_linear(banded), el = a.data() - lift->predict(banded, lift->from_response() ? &target_spindle : nullptr);
      const signal::BandPass bands[3] = {{0.0, 4.0, 1.0}, {4.0, 12.0, 1.0}, {12.0, 0.0, 1.0}};
      std::printf("  lift model: that error by band <4 / 4-12 / >12 Hz, rms over the target's rms, H:");
      for (const auto& b : bands) std::printf(" %.3f", signal::band_pass(eh, fs, b).norm() / a.data().norm());
      std::printf("; lift model:");
      for (const auto& b : bands) std::printf(" %.3f", signal::band_pass(el, fs, b).norm() / a.data().norm());
      std::printf("\n");
    }
  }

  std::vector<Row> rows;
  std::vector<std::unique_ptr<NoisyRig>> noisy_rigs;  // stretch-newton's noisy short-play rigs (sn_noise)
  // events=1: the best drive's error by the road's event windows (event_residual.hpp).
  std::vector<EventWindow> events;
  if (args.num("events", 0) > 0) {
    events = road_event_windows(road, rig.drive_channels(), off, args.num("event_before_s", 0.2), args.num("event_after_s", 0.6));
  }
  // gn, gn-secant, gn-linear (also oracle-rig's whole-record stages with probe_whole=gn-secant).
  auto make_gn = [&](const std::string& gkey) -> std::unique_ptr<control::Strategy> {
    // Gauss-Newton through the forward composite model (control/forward_composite.hpp): gn with
    // the residual SVR on drive lags, gn-secant with the plays' secants instead, gn-linear H alone.
    control::GaussNewtonOptions g;
    g.lambda = args.num("gn_lambda", 1e-3);
    g.cg_iterations = static_cast<int>(args.num("gn_cg", 60));
    g.damping_order = static_cast<int>(args.num("gn_order", 0));
    g.secant_segment_s = args.num("gn_segment_s", 0.0);
    g.residual_model = gkey == "gn";
    g.secants = gkey == "gn-secant" ? static_cast<int>(args.num("gn_secants", 6)) : static_cast<int>(args.num("gn_svr_secants", 0));
    control::NonlinearOptions fnl = nl;
    const auto w = split(args.text("gn_window", "-24,0,3"));
    fnl.window = {.first_lag = std::atoi(w.at(0).c_str()), .last_lag = std::atoi(w.at(1).c_str()), .stride = std::atoi(w.at(2).c_str())};
    fnl.residual_focus = args.num("gn_focus", 0.5);
    control::TrainingSet fd(fnl);
    if (g.residual_model && args.num("gn_noise", 1) > 0) control::add_forward_record(fd, forward.fir(), n, r, true);
    const std::string label = gkey == "gn" ? "gauss-newton" : gkey == "gn-secant" ? "gauss-newton-secant" : "gauss-newton-linear";
    return std::make_unique<control::GaussNewtonForward>(
        forward.fir(), [&](const signal::TimeHistory& e) { return ident.model.apply(e); }, std::move(fd), g,
        args.num("verbose", 0) > 0 ? control::Log{[](const std::string& m) { std::printf("      %s\n", m.c_str()); }} : control::Log{},
        label);
  };
  // fwls (also oracle-rig's whole-record stages with probe_whole=fwls): the step solved per
  // frequency through H (control/frequency_wls.hpp), its keys fwls_*.
  auto make_fwls = [&]() -> std::unique_ptr<control::Strategy> {
    control::FrequencyWlsOptions fw;
    fw.lambda = args.num("fwls_lambda", fw.lambda);
    fw.power = args.num("fwls_p", fw.power);
    fw.f_high_hz = it.correction_band.f_high_hz;
    fw.adapt = args.num("fwls_adapt", fw.adapt ? 1 : 0) > 0;
    fw.lambda_min = args.num("fwls_lambda_min", fw.lambda_min);
    fw.lambda_max = args.num("fwls_lambda_max", fw.lambda_max);
    fw.trust_first = args.num("fwls_trust_first", fw.trust_first ? 1 : 0) > 0;
    std::string bands_text = args.text("fwls_bands", "");  // '+' too, so that it fits in a strategies= entry
    std::replace(bands_text.begin(), bands_text.end(), '+', ',');
    for (const auto& f : split(bands_text)) fw.band_steps.push_back(std::atof(f.c_str()));
    control::Log log;
    if (args.num("verbose", 0) > 0) log = [](const std::string& line) { std::printf("      fwls: %s\n", line.c_str()); };
    return std::make_unique<control::FrequencyWls>(forward.fir(), [&](const signal::TimeHistory& e) { return ident.model.apply(e); },
                                                   fw, log, "fwls");
  };
  for (const std::string& asked_entry : split(args.text("strategies", "linear-full,linear,pc,pcf,oad"))) {
    // <strategy>@<remedy>:key=value:...: the keys for this entry alone, so that variants of one
    // strategy are compared in the same run.
    args = case_args;
    std::string suffix;
    const std::string entry = asked_entry.substr(0, asked_entry.find(':'));
    for (std::size_t at = asked_entry.find(':'); at != std::string::npos;) {
      const std::size_t next = asked_entry.find(':', at + 1);
      const std::string kv = asked_entry.substr(at + 1, next == std::string::npos ? std::string::npos : next - at - 1);
      const std::size_t eq = kv.find('=');
      if (eq == std::string::npos) {
        std::fprintf(stderr, "bench_composite_iteration: '%s' in '%s' is not key=value\n", kv.c_str(), asked_entry.c_str());
        std::exit(2);
      }
      args.kv[kv.substr(0, eq)] = kv.substr(eq + 1);
      if (kv.substr(0, eq) != "probe_stage_by_short") suffix += "/" + kv;
      at = next;
    }
    // <strategy>@<remedy>: the strategy run through staged_iterate (staged_iteration.hpp).
    const std::string key = entry.substr(0, entry.find('@'));
    const std::string remedy = entry.find('@') == std::string::npos ? "" : entry.substr(entry.find('@') + 1);
    if (!remedy.empty() && remedy != "horizon" && remedy != "soft" && remedy != "homotopy" && remedy != "event" && remedy != "march") {
      std::fprintf(stderr, "bench_composite_iteration: unknown remedy '%s' (horizon, soft, homotopy, event, march)\n", remedy.c_str());
      std::exit(2);
    }
    std::unique_ptr<control::Strategy> s;
    control::IterationOptions o = it;
    o.gain = gain;
    if (key == "linear-full") {
      s = std::make_unique<control::LinearIteration>([&](const signal::TimeHistory& e) { return ident.model.apply(e); },
                                                     Eigen::VectorXd{}, "linear-full");
      o.gain.reset();
    } else if (key == "linear") {
      s = std::make_unique<control::LinearIteration>([&](const signal::TimeHistory& e) { return ident.model.apply(e); });
    } else if (key == "pc") {
      s = std::make_unique<control::PredictCorrect>(composite);
    } else if (key == "pcf") {
      s = std::make_unique<control::PredictCorrect>(composite, Eigen::VectorXd{}, limits::forward_correction(forward, a, {}),
                                                    "predict-correct-forward");
    } else if (key == "oad") {
      s = std::make_unique<control::ObserveAdapt>(composite, d0, control::Log{}, control::AdaptUpdate::model_difference);
    } else if (key == "gn" || key == "gn-secant" || key == "gn-linear") {
      s = make_gn(key);
      if (args.num("gn_gain", 0) <= 0) o.gain.reset();
    } else if (key == "oracle" || key == "oracle-rig" || key == "gn-local") {
      std::unique_ptr<OracleNewton> oracle;
      if (key == "gn-local") {
        // The stretch's tangent from a composite model trained on its short plays (local_tangent.hpp).
        LocalTangentOptions lo;
        lo.perturbations = static_cast<int>(args.num("local_perturb", 4));
        lo.step = args.num("local_step", 0.03);
        lo.svr = args.num("local_svr", 1) > 0;
        const auto w = split(args.text("local_window", args.text("gn_window", "-24,0,3")));
        lo.window = {.first_lag = std::atoi(w.at(0).c_str()), .last_lag = std::atoi(w.at(1).c_str()), .stride = std::atoi(w.at(2).c_str())};
        lo.train.C = args.num("local_C", 1.0);
        lo.train.epsilon = args.num("local_eps", 0.01);
        lo.train.kernel.gamma = args.num("local_gamma", 0.0);
        lo.train.smo.tolerance = 1e-2;
        lo.max_points = static_cast<Eigen::Index>(args.num("local_points", 3000));
        lo.lambda = args.num("local_lambda", args.num("gn_lambda", 1e-3));
        lo.cg = static_cast<int>(args.num("local_cg", 100));
        lo.check = static_cast<int>(args.num("local_check", 3));
        lo.time_s = args.num("local_time_s", 0.0);
        lo.phi_len = args.num("local_phi_len", 0.3);
        if (args.num("local_check_gn", 0) > 0) {  // gn's g on the noise run, checked beside (as make_gn trains it)
          control::NonlinearOptions fnl = nl;
          const auto gw = split(args.text("gn_window", "-24,0,3"));
          fnl.window = {.first_lag = std::atoi(gw.at(0).c_str()), .last_lag = std::atoi(gw.at(1).c_str()), .stride = std::atoi(gw.at(2).c_str())};
          fnl.residual_focus = args.num("gn_focus", 0.5);
          control::TrainingSet fd(fnl);
          control::add_forward_record(fd, forward.fir(), n, r, true);
          lo.reference = std::make_shared<const control::NonlinearPart>(fd.train());
        }
        if (lo.perturbations < 0 || !(lo.step > 0) || lo.max_points < 1 || lo.cg < 1 || lo.check < 0 || !(lo.time_s >= 0) || !(lo.phi_len > 0) || lo.window.last_lag > 0) {
          std::fprintf(stderr, "bench_composite_iteration: gn-local needs local_perturb >= 0, local_step > 0, local_points >= 1, local_cg >= 1, "
                               "local_check >= 0, local_time_s >= 0 and a causal local_window\n");
          std::exit(2);
        }
        if (args.num("probe_stage_by_short", 0) <= 0 || remedy != "event" || args.text("probe_whole", "oracle") == "oracle") {
          std::fprintf(stderr, "bench_composite_iteration: gn-local runs as gn-local@event with probe_stage_by_short=1 and probe_whole=gn-secant (or gn-linear)\n");
          std::exit(2);
        }
        oracle = std::make_unique<LocalTangentGaussNewton>(c.plant(), [&](const signal::TimeHistory& e) { return ident.model.apply(e); },
                                                           forward.fir(), lo);
      } else {
        oracle = std::make_unique<OracleNewton>(c.plant(), [&](const signal::TimeHistory& e) { return ident.model.apply(e); },
                                                static_cast<int>(args.num("oracle_krylov", 20)), args.num("oracle_step", 1e-4),
                                                args.num("oracle_scale", 1.0));
      }
      if (key == "oracle-rig" || key == "gn-local") {
        ShortProbe p;
        p.back_s = args.num("probe_back_s", 0.5);
        p.lead_s = args.num("probe_lead_s", 1.0);
        p.ramp_s = args.num("probe_ramp_s", 0.25);
        p.rel_step = args.num("probe_step", 0.01);
        p.noise = args.num("probe_noise", 0.0);
        p.central = args.num("probe_central", 0) > 0;
        if (!(p.back_s >= 0) || !(p.lead_s >= 0) || !(p.ramp_s > 0) || !(p.rel_step > 0) || !(p.noise >= 0)) {
          std::fprintf(stderr, "bench_composite_iteration: oracle-rig needs probe_lead_s >= 0, probe_ramp_s > 0, probe_step > 0, probe_noise >= 0\n");
          std::exit(2);
        }
        oracle->use_short_probe(p, key);
      }
      if (const std::string whole = args.text("probe_whole", "oracle"); key != "oracle" && whole != "oracle") {
        if (whole != "gn-secant" && whole != "gn-linear" && whole != "linear-full" && whole != "fwls") {
          std::fprintf(stderr, "bench_composite_iteration: probe_whole=%s is none of oracle, gn-secant, gn-linear, linear-full, fwls\n", whole.c_str());
          std::exit(2);
        }
        std::unique_ptr<control::Strategy> cheap;
        if (whole == "linear-full") {
          cheap = std::make_unique<control::LinearIteration>([&](const signal::TimeHistory& e) { return ident.model.apply(e); },
                                                             Eigen::VectorXd{}, "linear-full");
        } else {
          cheap = whole == "fwls" ? make_fwls() : make_gn(whole);
        }
        s = std::make_unique<StretchOracle>(std::move(oracle), std::move(cheap));
      } else {
        s = std::move(oracle);
      }
      o.gain.reset();
    } else if (key == "gn-gated") {
      s = std::make_unique<GatedGaussNewton>(forward.fir(), [&](const signal::TimeHistory& e) { return ident.model.apply(e); }, c.plant(),
                                             args.num("gn_lambda", 1e-3), static_cast<int>(args.num("gn_cg", 60)));
      o.gain.reset();
    } else if (key == "gn-strut" || key == "gn-strut-gated") {
      StrutStateOptions so;
      so.high_pass_hz = args.num("strut_hp_hz", 1.0);
      so.bump_m = args.num("strut_bump", 0.05);
      so.rebound_m = args.num("strut_rebound", 0.07);
      so.stops = args.num("strut_stops", 1) > 0;
      so.switched = args.num("strut_switch", 1) > 0;
      const int taps = static_cast<int>(args.num("strut_taps", 100));
      if (taps < 1 || !(so.high_pass_hz > 0) || !(so.bump_m > 0) || !(so.rebound_m > 0)) {
        std::fprintf(stderr,
                     "bench_composite_iteration: gn-strut needs strut_taps >= 1 (got %d) and strut_hp_hz, strut_bump, strut_rebound > 0 "
                     "(got %g, %g, %g)\n",
                     taps, so.high_pass_hz, so.bump_m, so.rebound_m);
        std::exit(2);
      }
      s = std::make_unique<StrutGaussNewton>(forward.fir(), n.data(), r.data(), fs,
                                             [&](const signal::TimeHistory& e) { return ident.model.apply(e); }, so, taps,
                                             args.num("strut_ridge", 1e-3), args.num("gn_lambda", 1e-3), static_cast<int>(args.num("gn_cg", 60)),
                                             key == "gn-strut-gated" ? c.plant() : nullptr);
      o.gain.reset();
    } else if (key == "fwls") {
      s = make_fwls();
      o.gain.reset();
    } else if (key == "stretch-newton") {
      // The campaign's "stretch-newton" (control/stretch_newton.hpp): the stretch passes on short
      // plays of this rig, fwls on the whole record, through control::iterate; its defaults unless
      // the @event / probe keys are given.
      control::StretchNewtonOptions sn;
      sn.tau = it.tau;
      sn.above_tau = args.num("event_above_tau", sn.above_tau);
      sn.between = static_cast<int>(args.num("event_between", sn.between));
      sn.horizon_step_s = args.num("event_step_s", sn.horizon_step_s);
      sn.horizon_lead_s = args.num("event_lead_s", sn.horizon_lead_s);
      sn.horizon_tail_s = args.num("event_tail_s", sn.horizon_tail_s);
      sn.smooth_s = args.num("event_smooth_s", sn.smooth_s);
      sn.share = args.num("event_share", sn.share);
      sn.back_s = args.num("probe_back_s", sn.back_s);
      sn.lead_in_s = args.num("probe_lead_s", sn.lead_in_s);
      sn.ramp_s = args.num("probe_ramp_s", sn.ramp_s);
      sn.settle_s = args.num("probe_settle_s", sn.settle_s);
      sn.krylov = static_cast<int>(args.num("oracle_krylov", sn.krylov));
      sn.probe_step = args.num("probe_step", sn.probe_step);
      sn.mild_linear = args.num("sn_mild_linear", sn.mild_linear ? 1 : 0) > 0;
      sn.stretches = static_cast<int>(args.num("event_stretches", sn.stretches));
      sn.first_stretches = static_cast<int>(args.num("event_first_stretches", sn.first_stretches));
      sn.gap_s = args.num("event_gap_s", sn.gap_s);
      sn.min_stretch_share = args.num("event_stretch_share", sn.min_stretch_share);
      sn.own_steps = args.num("sn_own_steps", sn.own_steps ? 1 : 0) > 0;
      sn.retry_pass_alone = args.num("sn_retry", sn.retry_pass_alone ? 1 : 0) > 0;
      control::Log log;
      if (args.num("verbose", 0) > 0) log = [](const std::string& line) { std::printf("      stretch-newton: %s\n", line.c_str()); };
      // sn_noise > 0: its short plays measured with that share of each channel's rms as noise.
      control::Rig* short_rig = &rig;
      if (const double share = args.num("sn_noise", 0.0); share > 0) {
        noisy_rigs.push_back(std::make_unique<NoisyRig>(rig, signal::rms(a), share));
        short_rig = noisy_rigs.back().get();
      }
      s = std::make_unique<control::StretchNewton>(*short_rig, [&](const signal::TimeHistory& e) { return ident.model.apply(e); },
                                                   make_fwls(), it.correction_band, sn, log);
      o.gain.reset();
    } else if (key == "oa") {
      s = std::make_unique<control::ObserveAdapt>(composite, d0);
    } else {
      std::fprintf(stderr, "bench_composite_iteration: unknown strategy '%s'\n", key.c_str());
      std::exit(2);
    }
    const double alpha = args.num("start", 1.0);
    std::shared_ptr<control::Strategy> inner = std::move(s);
    std::shared_ptr<control::Strategy> first = inner;
    if (args.text("first_from", "") == "pc") first = std::make_shared<FirstFrom>(inner, std::make_shared<control::PredictCorrect>(composite));
    if (lift) {
      first = std::make_shared<LiftFirst>(inner, lift, [&](const signal::TimeHistory& e) { return ident.model.apply(e); },
                                          static_cast<int>(args.num("lift_steps", 20)), static_cast<int>(args.num("lift_cg", 60)),
                                          args.num("lift_lambda", 1e-3), it.correction_band);
    }
    if (args.num("start_low_hz", 0) > 0 || args.num("start_high_hz", 0) > 0) {
      // Both: the band between them.
      first = std::make_shared<StartBetween>(first, truth, alpha,
                                             signal::BandPass{args.num("start_high_hz", 0), args.num("start_low_hz", 0), 0.5});
    } else if (alpha != 1.0) {
      first = std::make_shared<StartBetween>(first, truth, alpha);
    }
    if (const auto w = split(args.text("start_window", "")); !w.empty()) {
      if (w.size() != 2 || !(std::atof(w[0].c_str()) < std::atof(w[1].c_str()))) {
        std::fprintf(stderr, "bench_composite_iteration: start_window=from,to [s] with from < to\n");
        std::exit(2);
      }
      first = std::make_shared<StartInWindow>(first, truth, std::atof(w[0].c_str()), std::atof(w[1].c_str()),
                                              args.num("start_window_out", 0) > 0);
    }
    if (args.num("flight_floor", 0) > 0) first = std::make_shared<FlightFloor>(first, c.plant(), args.num("flight_floor", 0));
    if (args.num("event_iterations", 0) > 0) {
      const auto ramp = static_cast<Eigen::Index>(std::lround(args.num("flight_ramp_s", 0.02) * fs));
      const Eigen::VectorXd near = flight_map(rig.plant(), truth, ramp).rowwise().maxCoeff();
      first = std::make_shared<EventWeights>(first, near, args.num("event_floor", 0.2), static_cast<int>(args.num("event_iterations", 0)));
    }
    if (args.num("flight_drop", 0) > 0 || args.num("flight_hold", 0) > 0) {
      const auto ramp = static_cast<Eigen::Index>(std::lround(args.num("flight_ramp_s", 0.02) * fs));
      first = std::make_shared<FlightClearance>(first, flight_map(rig.plant(), truth, ramp), args.num("flight_drop", 0),
                                                args.num("flight_hold", 0) > 0);
    }
    Row row{inner->name() + (remedy.empty() ? "" : "@" + remedy), {}, 0, 0, 0, 0, {}, false};
    const std::vector<std::string> levels = split(args.text("levels", ""));
    if (!remedy.empty()) {
      if (o.gain) {
        std::fprintf(stderr, "bench_composite_iteration: %s: a remedy runs full steps, not with the gain schedule\n", entry.c_str());
        std::exit(2);
      }
      StageFn stages;
      if (remedy == "event") {
        EventHorizonOptions eo;
        eo.plain = static_cast<int>(args.num("event_plain", 0));
        eo.between = static_cast<int>(args.num("event_between", 4));
        eo.step_s = args.num("event_step_s", 0.2);
        eo.lead_s = args.num("event_lead_s", 0.1);
        eo.tail_s = args.num("event_tail_s", 1.0);
        eo.smooth_s = args.num("event_smooth_s", 0.25);
        eo.share = args.num("event_share", 0.1);
        eo.min_share = args.num("event_min_share", 0.0);
        eo.min_max_m = args.num("event_above_tau", 0.0) * it.tau;
        if (!(eo.step_s > 0) || !(eo.smooth_s > 0) || !(eo.share > 0 && eo.share < 1) || eo.plain < 0 || !(eo.min_share >= 0 && eo.min_share < 1) ||
            !(eo.min_max_m >= 0)) {
          std::fprintf(stderr,
                       "bench_composite_iteration: @event needs event_step_s, event_smooth_s > 0, event_share in (0, 1), event_plain >= 0, "
                       "event_min_share in [0, 1), event_above_tau >= 0\n");
          std::exit(2);
        }
        const int stretches = static_cast<int>(args.num("event_stretches", 1));
        if (stretches > 1 || args.num("event_worst_channel", 0) > 0 || args.num("event_max_s", 0) > 0 || args.num("event_horizons", 0) > 0 ||
            args.num("event_repeat", 1) > 1 || args.num("event_stretch_share", 0) > 0 || args.num("event_first_stretches", 0) > 0) {
          stages = multi_event_stages(a, {eo, std::max(1, stretches), args.num("event_gap_s", 3.0), args.num("event_worst_channel", 0) > 0,
                                          args.num("event_max_s", 0.0), static_cast<int>(args.num("event_horizons", 0)),
                                          static_cast<int>(args.num("event_repeat", 1)), args.num("event_stretch_share", 0.0),
                                          static_cast<int>(args.num("event_first_stretches", 0))});
        } else {
          stages = event_horizon_stages(a, eo);
        }
      } else if (remedy == "march") {
        MarchOptions mo;
        mo.window_s = args.num("march_window_s", 1.0);
        mo.hop_s = args.num("march_hop_s", mo.window_s);
        mo.overlap_s = args.num("march_overlap_s", 0.2);
        mo.back_s = args.num("march_back_s", 0.5);
        mo.lead_s = args.num("march_lead_s", 1.0);
        mo.ramp_s = args.num("probe_ramp_s", 0.25);
        mo.stall = args.num("march_stall", 0.02);
        mo.proposals = static_cast<int>(args.num("march_proposals", 3));
        mo.tau = it.tau;
        mo.escalate = key == "oracle-rig" ? static_cast<int>(args.num("march_escalate", 2)) : 0;
        mo.escalate_above = args.num("march_escalate_above", 0.1);
        mo.escalate_step_s = args.num("march_escalate_step_s", 0.0);
        if (!(mo.window_s > 0) || !(mo.hop_s > 0) || !(mo.overlap_s >= 0 && mo.overlap_s <= mo.back_s) || !(mo.lead_s >= 0) ||
            !(mo.ramp_s > 0) || mo.proposals < 1) {
          std::fprintf(stderr, "bench_composite_iteration: @march needs march_window_s, march_hop_s, probe_ramp_s > 0, "
                               "0 <= march_overlap_s <= march_back_s, march_lead_s >= 0, march_proposals >= 1\n");
          std::exit(2);
        }
        stages = march_stages(a, mo);
      } else if (remedy == "homotopy") {
        std::vector<double> lambdas;
        for (const auto& l : split(args.text("homotopy", "0.25,0.5,0.75,1"))) lambdas.push_back(std::atof(l.c_str()));
        if (lambdas.empty() || !std::all_of(lambdas.begin(), lambdas.end(), [](double l) { return l > 0 && l <= 1; })) {
          std::fprintf(stderr, "bench_composite_iteration: homotopy= needs lambdas in (0, 1]\n");
          std::exit(2);
        }
        stages = homotopy_stages(a, lambdas);
      } else {
        const double grow = args.num("horizon_grow_s", a.duration() / 5.0);
        const double decay = remedy == "soft" ? args.num("horizon_decay_s", 2.0) : 0.0;
        if (!(grow >= 0) || (remedy == "soft" && !(decay > 0))) {
          std::fprintf(stderr, "bench_composite_iteration: horizon_grow_s must be >= 0 (0: a fixed horizon) and (soft) horizon_decay_s > 0\n");
          std::exit(2);
        }
        std::vector<double> listed;
        for (const auto& h : split(args.text("horizon_list", ""))) listed.push_back(std::atof(h.c_str()));
        stages = horizon_stages(a, args.num("horizon_first_s", grow), grow, decay, listed);
      }
      OracleNewton* oracle = dynamic_cast<OracleNewton*>(inner.get());
      if (auto* split_oracle = dynamic_cast<StretchOracle*>(inner.get())) oracle = &split_oracle->oracle();
      row.by_short = (args.num("probe_stage_by_short", 0) > 0 && oracle && (key == "oracle-rig" || key == "gn-local") && remedy == "event") ||
                     remedy == "march";
      if (row.by_short) row.name += "/short";
      row.name += suffix;
      row.result = staged_iterate(
          rig, *first, oracle, a, o, stages,
          [&](const control::IterationStep& st, const Stage& stage, double stage_m, bool full) {
            if (full) {
              std::printf("  %-24s iter %2d  %-12s max m_i %.4f%s (the stage's %.4f)  compute %5.1f s  [%.0f s]\n", row.name.c_str(),
                          st.iteration, stage.label.c_str(), st.max_error_ratio(), st.accepted ? " " : "*", stage_m, st.seconds_computing,
                          secs());
            } else {
              std::printf("  %-24s short %3d %-12s est. m_i %.4f%s (the stage's %.4f, by short plays)  compute %5.1f s  [%.0f s]\n",
                          row.name.c_str(), st.iteration, stage.label.c_str(), st.max_error_ratio(), st.accepted ? " " : "*", stage_m,
                          st.seconds_computing, secs());
            }
            std::fflush(stdout);
          },
          ShortStages{row.by_short, args.num("probe_pass_play", 1) > 0, args.num("probe_settle_s", 2.0), args.num("probe_noise", 0.0),
                      args.num("probe_pass_guard", 0) > 0, args.num("probe_pass_check", 0) > 0},
          oracle || row.by_short ? &row.shorts : nullptr);
      if (const auto* local = dynamic_cast<const LocalTangentGaussNewton*>(oracle); local && local->check_sums().count > 0) {
        const auto& cs = local->check_sums();
        std::printf("  %s: tangent check over %d stretch stages, mean |J v - exact| / |exact|: composite %.3f, H alone %.3f, short-play "
                    "difference %.3f, H plus the noise run's g %.3f (0: not checked)\n",
                    row.name.c_str(), cs.count, cs.composite / cs.count, cs.linear / cs.count, cs.short_fd / cs.count, cs.reference / cs.count);
      }
    } else if (levels.empty()) {
      row.name += suffix;
      row.result = control::iterate(rig, *first, a, o, [&](const control::IterationStep& st) {
        std::printf("  %-24s iter %2d  max m_i %.4f%s  compute %5.1f s  [%.0f s]%s\n", row.name.c_str(), st.iteration, st.max_error_ratio(),
                    st.accepted ? " " : "*", st.seconds_computing, secs(), worst_channel(a, st, args.num("channels", 0) > 0).c_str());
        std::fflush(stdout);
      });
    } else {
      row.name += "@levels";
      row.result = continuation(rig, first, inner, a, o, levels, split(args.text("level_plays", "")), [&](const control::IterationStep& st, double level, double stage_m) {
        std::printf("  %-24s iter %2d  level %.2f  max m_i %.4f%s (against the level's target %.4f)  compute %5.1f s  [%.0f s]\n", row.name.c_str(),
                    st.iteration, level, st.max_error_ratio(), st.accepted ? " " : "*", stage_m, st.seconds_computing, secs());
        std::fflush(stdout);
      });
    }
    if (row.shorts.empty()) {  // a strategy through control::iterate that makes its own short plays (stretch-newton)
      control::ShortPlayCount so_far;
      for (const auto& st : row.result.steps) {
        so_far.plays += st.short_plays.plays;
        so_far.seconds += st.short_plays.seconds;
        row.shorts.push_back(so_far);
      }
    }
    row.first_drift = drift(row.result.steps.front().drive, 0.3);
    row.last_drift = drift(row.result.steps.back().drive, 0.3);
    row.first_distance = (row.result.steps.front().drive.data() - truth.data()).norm() / linear_distance;
    row.best_distance = (row.result.best_step().drive.data() - truth.data()).norm() / linear_distance;
    print_error_location(row.name, a, row.result.best_step().response, off, fs);
    print_liftoff_match("first drive", rig.plant(), row.result.steps.front().drive, off);
    print_liftoff_match("best drive", rig.plant(), row.result.best_step().drive, off);
    print_flight_offset("first drive", row.result.steps.front().drive, truth, off);
    print_flight_offset("best drive", row.result.best_step().drive, truth, off);
    if (const auto w = split(args.text("dump_window", "")); w.size() == 2) {
      print_window_samples(std::atof(w[0].c_str()), std::atof(w[1].c_str()), static_cast<int>(args.num("dump_stride", 2)), a,
                           row.result.best_step().response, truth, row.result.steps.front().drive, row.result.best_step().drive,
                           flight_map(rig.plant(), truth, 0), flight_map(rig.plant(), row.result.best_step().drive, 0));
    }
    if (!events.empty()) {
      print_event_residual(row.name, events, a, row.result.best_step().response, row.result.best_step().drive, truth, off,
                           liftoff_samples(rig.plant(), row.result.best_step().drive));
    }
    rows.push_back(std::move(row));
  }

  const bool any_short = std::any_of(rows.begin(), rows.end(), [](const Row& x) { return x.by_short; });
  std::printf("\n[%s] max m_i per iteration ('*': rejected, the previous drive kept)%s\n%5s", c.name.c_str(),
              any_short ? "; an iteration is one full play of the record (/short rows: their stretch stages, judged by short plays, "
                          "are not iterations)"
                        : "",
              "iter");
  for (const auto& row : rows) std::printf(" %24s", row.name.c_str());
  std::printf("\n");
  for (int i = 0; i <= it.max_iterations; ++i) {
    std::printf("%5d", i);
    for (const auto& row : rows) {
      if (static_cast<std::size_t>(i) < row.result.steps.size()) {
        const auto& st = row.result.steps[static_cast<std::size_t>(i)];
        std::printf(" %23.4f%s", st.max_error_ratio(), st.accepted ? " " : "*");
      } else {
        std::printf(" %24s", "");
      }
    }
    std::printf("\n");
  }
  std::printf("\n%-24s %12s %14s %16s %20s %18s\n", "strategy", "to tau", "best max m_i", "compute/iter [s]", "drift <0.3 Hz [mm]",
              "|u - u*| first->best");
  for (const auto& row : rows) {
    int to_tau = -1;
    double compute = 0;
    for (const auto& st : row.result.steps) {
      compute += st.seconds_computing;
      if (to_tau < 0 && st.accepted && st.max_error_ratio() <= it.tau) to_tau = st.iteration;
    }
    char tau_text[32];
    if (to_tau >= 0) {
      std::snprintf(tau_text, sizeof tau_text, "%d", to_tau);
    } else {
      std::snprintf(tau_text, sizeof tau_text, "not in %d", it.max_iterations);
    }
    std::printf("%-24s %12s %9.4f (%2d) %16.1f %9.2f -> %6.2f %8.3f -> %6.3f\n", row.name.c_str(), tau_text,
                row.result.best_step().max_error_ratio(), row.result.best_step().iteration,
                compute / static_cast<double>(row.result.steps.size()), 1e3 * row.first_drift, 1e3 * row.last_drift, row.first_distance,
                row.best_distance);
  }
  // The issue's yardstick: the best max m_i among the first drive and the next k full plays.
  std::printf("\nbest max m_i within k full plays after the first drive (iteration 0..k)\n%-40s", "strategy");
  const int within[] = {3, 5, 10, 16};
  for (int k : within) std::printf(" %8d", k);
  std::printf("\n");
  for (const auto& row : rows) {
    std::printf("%-40s", row.name.c_str());
    for (int k : within) {
      double best = 0;
      bool any = false;
      for (const auto& st : row.result.steps) {
        if (st.iteration > k) continue;
        best = any ? std::min(best, st.max_error_ratio()) : st.max_error_ratio();
        any = true;
      }
      if (k <= it.max_iterations && any) {
        std::printf(" %8.4f", best);
      } else {
        std::printf(" %8s", "-");
      }
    }
    std::printf("\n");
  }
  for (const auto& row : rows) {
    if (row.shorts.empty() || row.shorts.back().plays == 0) continue;
    std::printf("\n%s: short plays so far (probes and stage judgements) and their rig seconds, per full play\n%5s %8s %10s %12s\n",
                row.name.c_str(), "iter", "short", "rig s", "full rig s");
    for (std::size_t i = 0; i < row.shorts.size() && i < row.result.steps.size(); ++i) {
      std::printf("%5d %8d %10.0f %12.0f\n", row.result.steps[i].iteration, row.shorts[i].plays, row.shorts[i].seconds,
                  static_cast<double>(i + 1) * a.duration());
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  const std::optional<Args> parsed = bench::parse_args(argc, argv, "bench_composite_iteration");
  if (!parsed) return 2;
  const Args& args = *parsed;
  std::vector<Case> cases;
  campaign::RoadSpec rough;
  rough.roughness_level = args.num("roughness", 0.06);
  rough.bump_height = args.num("bump_height", 0.10);
  rough.bumps = static_cast<int>(args.num("bumps", 20));
  campaign::RoadSpec corners_road = rough;
  corners_road.roughness_level = args.num("corners_roughness", 0.09);
  corners_road.bump_height = args.num("corners_bump_height", 0.15);
  campaign::RoadSpec demo_road;
  const auto road_seed = static_cast<std::uint64_t>(args.num("road_seed", static_cast<double>(demo_road.seed)));
  rough.seed = corners_road.seed = demo_road.seed = road_seed;
  for (const auto& name : split(args.text("cases", "trailer,corners,demo"))) {
    if (name == "trailer") {
      const sim::TrailerParams p = trailer_variant(args.num("symmetric_damping", 0) > 0, args.num("no_stops", 0) > 0,
                                                   args.num("no_saturation", 0) > 0);
      cases.push_back({name, [p] { return std::make_unique<sim::TrailerAxle>(p); }, rough, args.num("noise_level", 0.04),
                       -100, 200, 1e-3, sysid::RegularizerKind::Band});
    } else if (name == "corners") {
      // corners_linear=1: every nonlinearity off (the tires too); corners_symmetric_damping,
      // corners_no_stops, corners_no_saturation: one at a time, the tires still lifting.
      sim::CornersParams p;
      p.linear = args.num("corners_linear", 0) > 0;
      if (args.num("corners_symmetric_damping", 0) > 0) {
        p.suspension.damping_compression = p.suspension.damping_rebound = 0.5 * (p.suspension.damping_compression + p.suspension.damping_rebound);
      }
      if (args.num("corners_no_stops", 0) > 0) p.suspension.bump_clearance = p.suspension.rebound_clearance = 10.0;
      if (args.num("corners_no_saturation", 0) > 0) {
        p.servo.max_velocity = 1e3;
        p.servo.stroke_limit = 10.0;
      }
      cases.push_back({name, [p] { return std::make_unique<sim::CornersVehicle>(p); }, corners_road,
                       args.num("corners_noise_level", 0.06), -50, 100, 1e-3, sysid::RegularizerKind::Ridge});
    } else if (name == "demo") {
      cases.push_back({name, [] { return std::make_unique<sim::TrailerAxle>(sim::TrailerParams{}); }, demo_road, 0.025, -100, 200, 1e-3, sysid::RegularizerKind::Band});
    } else {
      std::fprintf(stderr, "bench_composite_iteration: unknown case '%s' (trailer, corners, demo)\n", name.c_str());
      return 2;
    }
  }
  for (const auto& c : cases) run_case(c, args);
  return 0;
}
