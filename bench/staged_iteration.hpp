#pragma once
// Two ways out of the trailer's basin that change what each play is asked (issue 16), and the
// loop that runs them (bench_composite_iteration, strategy keys `<strategy>@horizon`, `@soft`,
// `@event`, `@homotopy`):
// - time-horizon continuation: the plant is causal, so in a whole-record step the error late in
//   the record pulls on the early drive. Proposal k counts the error only on [0, T_k] (softly: a
//   weight decaying beyond T_k), T_k growing per proposal, so the drive is converged from the
//   start forward and each stretch starts from the right state; `@event` steps the horizon
//   finely through the worst stretch of the measured error only (event_horizon_stages);
// - homotopy on the target: proposal k aims at y0 + lambda_k (y* - y0), y0 the first drive's
//   response, lambda_k growing to 1, so each step corrects towards a nearby point on a path
//   instead of jumping to y*.

#include "basin_probes.hpp"

#include "rigdrive/control/iteration.hpp"
#include "rigdrive/control/worst_stretch.hpp"
#include "rigdrive/signal/filter.hpp"
#include "rigdrive/signal/metrics.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <memory>
#include <optional>
#include <random>
#include <utility>
#include <string>
#include <vector>

namespace rigdrive::bench {

// Rows of a short play that judges a stage (with ShortStages::on): played from `first` (may be
// < 0) after a ramp of `ramp` samples, spliced into the last known response on [from, end).
struct ShortWindow {
  Eigen::Index first = 0, from = 0, end = 0, ramp = 0;
};

// What one proposal is asked: the target it steers to and the per-sample weight of its error
// (empty: the whole record). A play is kept when its weighted max m_i against that target is no
// larger than the current drive's, so a step that fixes [0, T_k] is not refused for what it does
// beyond.
struct Stage {
  signal::TimeHistory target;
  Eigen::VectorXd weight;
  std::string label;
  double window_from_s = -1;  // @event's stretch stages: where the stretch starts (a short probe's window); else -1
  std::optional<ShortWindow> short_window{};  // @march: the stage judged by a short play of these rows (any strategy)
  Eigen::VectorXd correction_mask{};        // per sample, on the proposal's change of the drive; empty: none
  bool play_only = false;                   // @march's pass end: the current drive played in full, nothing proposed
};
// `current`: the drive the proposal starts from (the stage's best so far).
using StageFn = std::function<Stage(int proposal, const control::IterationStep& first, const control::IterationStep& current)>;

// 1 up to horizon_s, then exp(-(t - horizon_s) / decay_s); decay_s = 0: 0 beyond.
inline Eigen::VectorXd horizon_weight(Eigen::Index samples, double fs, double horizon_s, double decay_s) {
  Eigen::VectorXd w(samples);
  for (Eigen::Index t = 0; t < samples; ++t) {
    const double beyond = static_cast<double>(t) / fs - horizon_s;
    w[t] = beyond <= 0 ? 1.0 : decay_s > 0 ? std::exp(-beyond / decay_s) : 0.0;
  }
  return w;
}

// m_i with each sample's error and target weighted by w (empty: the plain m_i).
inline Eigen::VectorXd weighted_error_ratio(const Eigen::MatrixXd& target, const Eigen::MatrixXd& response, const Eigen::VectorXd& w) {
  if (w.size() == 0) return signal::rms_error_ratio(target, response);
  const Eigen::MatrixXd e = w.asDiagonal() * (target - response), a = w.asDiagonal() * target;
  return (e.colwise().norm().array() / a.colwise().norm().array()).matrix().transpose();
}

// `full`: the step is a full play (a row of the m_i table); else a stretch stage judged by a
// short play (probe_stage_by_short), whose m_i is the estimate spliced from short plays.
using StagedProgress = std::function<void(const control::IterationStep&, const Stage&, double stage_max_m, bool full)>;

// Short plays spent up to a full play: the oracle's probes plus the stages' own, and their rig seconds.
using ShortPlayCount = control::ShortPlayCount;

// control::iterate's loop without the gain schedule (full steps, halved after a rejection, back to
// 1 when the stage changes), each proposal with its stage. `oracle`: the strategy's own time weight
// when it has one (the oracle's GMRES then minimizes the weighted residual); any other strategy is
// asked for best_response + w o (target - best_response). Every step's m_i is against the full
// target; the result's best is the play with the least max m_i there, whatever its stage.
//
// `by_short.on` (oracle-rig only): a stretch stage is judged by short plays of its window
// instead of a full play: the current drive's (its response on the window refreshed, since the
// last stage's horizon was shorter) and the proposal's, each spliced into the last known response
// on [from, horizon). Only full plays count against opt.max_iterations and are result.steps: the
// first drive, one play of the drive the stretch pass leaves (the whole record's error is then
// known again) and the whole-record stages. Without `pass_play` that drive is not played: one
// more short play of the last window, `settle_s` longer (the plant's memory, so that beyond it the
// drive and so the response are the last full play's), gives its estimated response instead.
// `pass_guard`: a pass whose drive that estimate puts above the drive it started from (by max
// m_i) is refused, and the loop goes on from that drive: each stage counts the error only up to
// its horizon, so a pass can leave the record worse after its stretch.
// `shorts`: per result step, the short plays so far.
// `noise`: on each short play's response, as a share of each channel's rms (ShortProbe::noise).
// A stage with its own short_window (@march) is judged by short plays with any strategy, and its
// window's response is measured again only when the window moved or the drive changed elsewhere.
// `check_estimate` (a diagnostic, no rig would do it): the estimated drive also played in full,
// uncounted, to print how far the estimate's max m_i is from the measured one.
struct ShortStages {
  bool on = false, pass_play = true;
  double settle_s = 2.0, noise = 0.0;
  bool pass_guard = false;
  bool check_estimate = false;
};
inline control::IterationResult staged_iterate(control::Rig& rig, control::Strategy& strategy, OracleNewton* oracle,
                                               const signal::TimeHistory& target, const control::IterationOptions& opt,
                                               const StageFn& stage_of, const StagedProgress& progress, const ShortStages& by_short_opt = {},
                                               std::vector<ShortPlayCount>* shorts = nullptr) {
  using clock = std::chrono::steady_clock;
  auto since = [](clock::time_point t) { return std::chrono::duration<double>(clock::now() - t).count(); };
  const double fs = rig.sample_rate();
  auto band = [&](const Eigen::MatrixXd& x) -> Eigen::MatrixXd {
    const bool limited = opt.correction_band.f_low_hz > 0.0 || opt.correction_band.f_high_hz > 0.0;
    return limited ? signal::band_pass(x, fs, opt.correction_band) : x;
  };
  control::IterationResult result;
  result.strategy = strategy.name();
  ShortPlayCount own;  // the stages' own short plays (not the oracle's probes)
  std::mt19937 rng{61};
  auto count_shorts = [&] {
    if (!shorts) return;
    ShortPlayCount c = own;
    if (oracle) {
      c.plays += oracle->short_plays().plays;
      c.seconds += oracle->short_plays().seconds;
    }
    shorts->push_back(c);
  };
  auto play = [&](signal::TimeHistory drive, int iteration, double step, double computing) {
    control::IterationStep s;
    s.iteration = iteration;
    s.step = step;
    s.response = rig.play(drive);
    s.drive = std::move(drive);
    s.error_ratio = signal::rms_error_ratio(target, s.response);
    s.seconds_computing = computing;
    strategy.observe(s.drive, s.response);
    return s;
  };
  auto t0 = clock::now();
  signal::TimeHistory c0 = strategy.first_drive(target);
  c0.data() = band(c0.data());
  result.steps.push_back(play(std::move(c0), 0, 1.0, since(t0)));
  count_shorts();
  // The drive the next proposal starts from (the stage's best). With stage_by_short it may not
  // have had a full play: its response is then the last known one with short plays spliced in.
  // `iteration`: the proposal that made it (event_horizon_stages tells a refused proposal by it).
  control::IterationStep current = result.steps.front();
  bool current_played = true;
  control::IterationStep pass_start;  // the drive the running stretch pass started from (pass_guard)
  // @march: the rows on which current.response is a measurement of current.drive (all: a full play).
  bool measured_all = true;
  Eigen::Index measured_first = 0, measured_end = 0;
  double step = 1.0;
  std::string last_label;
  int full = 0;
  Eigen::Index first = 0, from = 0, end = 0, ramp = 0;  // the last stretch stage's short-play window
  for (int proposal = 1; full < opt.max_iterations; ++proposal) {
    if ((result.best_step().error_ratio.array() <= opt.tau).all()) break;
    const Stage stage = stage_of(proposal, result.steps.front(), current);
    if (stage.label != last_label) step = 1.0;
    last_label = stage.label;
    if (oracle) {
      oracle->set_time_weight(stage.weight);
      oracle->set_window_from(stage.window_from_s);
    }
    if (stage.play_only && current_played) {
      result.stop_reason = "a pass changed nothing";
      break;
    }
    const bool by_short = by_short_opt.on && ((oracle && oracle->in_stretch()) || stage.short_window.has_value());
    // by_short: the window's short plays, spliced into `current`'s response on [from, end).
    auto short_response = [&](const signal::TimeHistory& u) {
      signal::TimeHistory y = current.response;
      Eigen::MatrixXd part = short_play(rig, u, first, from, end, ramp, &own.seconds);
      ++own.plays;
      add_probe_noise(part, signal::rms(current.response), by_short_opt.noise, rng);
      const Eigen::Index lo = std::max<Eigen::Index>(0, first);
      y.data().middleRows(from, end - from) = part.middleRows(from - lo, end - from);
      return y;
    };
    if (!by_short && !current_played && !by_short_opt.pass_play) {  // the pass is done: its drive estimated
      end = std::min(current.drive.samples(), end + static_cast<Eigen::Index>(std::lround(by_short_opt.settle_s * fs)));
      current.response = short_response(current.drive);
      current.error_ratio = signal::rms_error_ratio(target, current.response);
      current_played = true;
      std::printf("      the stretch pass's drive, estimated by a short play to %.2f s: max m_i %.4f", static_cast<double>(end) / fs,
                  current.max_error_ratio());
      if (by_short_opt.check_estimate) {
        const signal::TimeHistory measured = rig.play(current.drive);
        std::printf(" (played in full, uncounted: %.4f; the estimate against that play: max m_i %.4f)",
                    signal::rms_error_ratio(target, measured).maxCoeff(),
                    signal::rms_error_ratio(measured, current.response).maxCoeff());
      }
      std::printf("\n");
      if (by_short_opt.pass_guard && current.max_error_ratio() > pass_start.max_error_ratio()) {
        std::printf("      the pass refused: back to its start's %.4f\n", pass_start.max_error_ratio());
        current = pass_start;
      }
    }
    if (!by_short && !current_played) {  // the stretch pass is done: one full play of its drive
      control::IterationStep s = play(current.drive, ++full, step, 0.0);
      s.note = "the stretch pass's drive, played in full";
      const int made_by = current.iteration;
      current = s;
      current.iteration = made_by;
      current_played = true;
      measured_all = true;
      result.steps.push_back(std::move(s));
      count_shorts();
      if (result.steps.back().max_error_ratio() < result.best_step().max_error_ratio()) result.best = result.steps.size() - 1;
      if (progress) progress(result.steps.back(), Stage{target, {}, "pass played"}, result.steps.back().max_error_ratio(), true);
      if (full >= opt.max_iterations || (result.best_step().error_ratio.array() <= opt.tau).all()) break;
    }
    if (stage.play_only) continue;
    if (by_short && stage.short_window) {
      first = stage.short_window->first;
      from = stage.short_window->from;
      end = stage.short_window->end;
      ramp = stage.short_window->ramp;
      if (!measured_all && (measured_first != first || measured_end != end)) {
        current.response = short_response(current.drive);
        measured_first = first;
        measured_end = end;
      }
    } else if (by_short) {
      if (current_played) pass_start = current;
      Eigen::Index next_first = 0, next_from = 0, next_end = 0, next_ramp = 0;
      oracle->stretch_rows(fs, next_first, next_from, next_end, next_ramp);
      if (!current_played && !by_short_opt.pass_play && next_from != from) {
        // A pass over several stretches (multi_event_stages) moves on to the next: the one it
        // leaves is estimated `settle_s` past its last horizon first, as at the pass's end.
        end = std::min(current.drive.samples(), end + static_cast<Eigen::Index>(std::lround(by_short_opt.settle_s * fs)));
        current.response = short_response(current.drive);
      }
      first = next_first;
      from = next_from;
      end = next_end;
      ramp = next_ramp;
      current.response = short_response(current.drive);
    }
    t0 = clock::now();
    signal::TimeHistory asked = stage.target;
    if ((!oracle || (stage.short_window && !oracle->in_stretch())) && stage.weight.size()) {
      asked.data() = current.response.data() + stage.weight.asDiagonal() * (stage.target.data() - current.response.data());
    }
    const signal::TimeHistory candidate = strategy.propose(asked, current.drive, current.response);
    signal::TimeHistory drive = current.drive;
    if (stage.correction_mask.size()) {
      // band-passed again after the mask, whose edges would leave content below the band (drift)
      drive.data() += step * band(stage.correction_mask.asDiagonal() * band(candidate.data() - current.drive.data()));
    } else {
      drive.data() += step * band(candidate.data() - current.drive.data());
    }
    control::IterationStep s;
    if (by_short) {
      s.iteration = proposal;
      s.step = step;
      s.response = short_response(drive);
      s.drive = std::move(drive);
      s.error_ratio = signal::rms_error_ratio(target, s.response);
      s.seconds_computing = since(t0);
    } else {
      s = play(std::move(drive), ++full, step, since(t0));
    }
    const double before = weighted_error_ratio(stage.target.data(), current.response.data(), stage.weight).maxCoeff();
    const double now = weighted_error_ratio(stage.target.data(), s.response.data(), stage.weight).maxCoeff();
    if (now > before) {
      s.accepted = false;
      s.note = "the stage's max m_i grew: kept the previous drive, step halved";
      step /= 2.0;
    }
    if (s.accepted) {
      current = s;
      current.iteration = proposal;
      current_played = !by_short;
      measured_all = !by_short;
      measured_first = first;
      measured_end = end;
    }
    if (by_short) {
      if (progress) progress(s, stage, now, false);
    } else {
      result.steps.push_back(std::move(s));
      count_shorts();
      if (result.steps.back().max_error_ratio() < result.best_step().max_error_ratio()) result.best = result.steps.size() - 1;
      if (progress) progress(result.steps.back(), stage, now, true);
    }
    if (step < opt.min_step) {
      result.stop_reason = "diverging: step fell below the minimum";
      break;
    }
  }
  if (oracle) {
    oracle->set_time_weight({});
    oracle->set_window_from(-1);
  }
  result.converged = (result.best_step().error_ratio.array() <= opt.tau).all();
  return result;
}

// Time-horizon continuation: proposal k counts the error up to T_k = first_s + (k - 1) grow_s
// (at most the record), beyond it weighted by exp(-(t - T_k) / decay_s) (0: not at all).
// With `listed` horizons, proposal k's is listed[k - 1] instead, the whole record after the list
// (event by event: horizons stepped finely through one stretch).
inline StageFn horizon_stages(const signal::TimeHistory& target, double first_s, double grow_s, double decay_s,
                              std::vector<double> listed = {}) {
  return [=](int proposal, const control::IterationStep&, const control::IterationStep&) {
    const auto k = static_cast<std::size_t>(proposal - 1);
    const double horizon = !listed.empty() ? (k < listed.size() ? std::min(target.duration(), listed[k]) : target.duration())
                                           : std::min(target.duration(), first_s + (proposal - 1) * grow_s);
    char label[48];
    std::snprintf(label, sizeof label, "T %.1f s", horizon);
    Eigen::VectorXd w;
    if (horizon < target.duration()) w = horizon_weight(target.samples(), target.sample_rate(), horizon, decay_s);
    return Stage{target, w, label};
  };
}

// Homotopy on the target: proposal k aims at y0 + lambda_k (y* - y0), y0 the first drive's
// response, lambda_k = lambdas[k - 1] (the last one repeated).
inline StageFn homotopy_stages(const signal::TimeHistory& target, std::vector<double> lambdas) {
  return [=](int proposal, const control::IterationStep& first, const control::IterationStep&) {
    const double lambda = lambdas[std::min<std::size_t>(static_cast<std::size_t>(proposal - 1), lambdas.size() - 1)];
    signal::TimeHistory aim = target;
    aim.data() = first.response.data() + lambda * (target.data() - first.response.data());
    char label[48];
    std::snprintf(label, sizeof label, "lambda %.2f", lambda);
    return Stage{aim, {}, label};
  };
}

// The stretch that holds the most error (control/worst_stretch.hpp), in seconds.
inline std::pair<double, double> worst_stretch(const signal::TimeHistory& target, const signal::TimeHistory& response, double smooth_s,
                                               double share) {
  const control::ErrorStretch s = control::worst_stretch(target, response, smooth_s, share);
  const double fs = target.sample_rate();
  return {static_cast<double>(s.first) / fs, static_cast<double>(s.last) / fs};
}

// Time-horizon continuation event by event, from the measured error only (a rig can run it):
// `plain` proposals on the whole record, then the worst stretch of the current drive's error
// (worst_stretch) is stepped through: horizons from its start - `lead_s` in steps of `step_s` to
// its end + `tail_s` (the flights after an event last on), each tried once more when its play is
// refused, then `between` proposals on the whole record, then the next pass. With `min_share` > 0
// a pass is only stepped when its stretch holds at least that share of the error energy, and with
// `min_max_m` > 0 only while the max m_i is above it (else `between` more whole-record proposals):
// the short plays go only to an error that is one event's and still far from the goal.
struct EventHorizonOptions {
  int plain = 0, between = 4;
  double step_s = 0.2, lead_s = 0.1, tail_s = 1.0, smooth_s = 0.25, share = 0.1, min_share = 0.0, min_max_m = 0.0;
};
inline StageFn event_horizon_stages(const signal::TimeHistory& target, const EventHorizonOptions& o) {
  auto horizons = std::make_shared<std::vector<double>>();
  auto next = std::make_shared<std::size_t>(0);
  auto whole_left = std::make_shared<int>(o.plain);
  auto retried = std::make_shared<bool>(false);
  return [=](int proposal, const control::IterationStep&, const control::IterationStep& current) {
    if (*whole_left <= 0 && *next >= horizons->size()) {  // a new pass: find the stretch
      const auto [from, to] = worst_stretch(target, current.response, o.smooth_s, o.share);
      horizons->clear();
      for (double h = std::max(o.step_s, from - o.lead_s); h < to + o.tail_s + 1e-9; h += o.step_s) horizons->push_back(h);
      *next = 0;
      const double fs = target.sample_rate();
      const Eigen::MatrixXd e = (target.data() - current.response.data()) * signal::rms(target).cwiseInverse().asDiagonal();
      const auto a = static_cast<Eigen::Index>(from * fs), b = static_cast<Eigen::Index>(to * fs);
      const double held = e.middleRows(a, b - a).squaredNorm() / e.squaredNorm();
      const bool share_low = held < o.min_share, near_goal = current.max_error_ratio() <= o.min_max_m;
      std::printf("      event horizon: the worst stretch %.2f-%.2f s (%.1f %% of the error energy), %zu horizons%s\n", from, to, 100.0 * held,
                  horizons->size(), share_low ? ": below event_min_share, not stepped" : near_goal ? ": max m_i below event_above_tau x tau, not stepped" : "");
      if (share_low || near_goal) {
        horizons->clear();
        *whole_left = std::max(1, o.between) - 1;
        return Stage{target, {}, "whole"};
      }
    }
    // A horizon whose play was refused is tried once more (at the halved step) before the next:
    // stepping on past a stretch left wrong builds on it.
    const bool refused = *next > 0 && *next <= horizons->size() && current.iteration != proposal - 1;
    if (refused && !*retried && (*next < horizons->size() || *whole_left == std::max(1, o.between))) {
      *retried = true;
      const double h = (*horizons)[*next - 1];
      char label[48];
      std::snprintf(label, sizeof label, "T %.2f s", h);
      return Stage{target, horizon_weight(target.samples(), target.sample_rate(), h, 0.0), label, horizons->front()};
    }
    *retried = false;
    if (*next < horizons->size()) {
      const double h = (*horizons)[(*next)++];
      if (*next == horizons->size()) *whole_left = std::max(1, o.between);
      char label[48];
      std::snprintf(label, sizeof label, "T %.2f s", h);
      return Stage{target, horizon_weight(target.samples(), target.sample_rate(), h, 0.0), label, horizons->front()};
    }
    --*whole_left;
    return Stage{target, {}, "whole"};
  };
}

}  // namespace rigdrive::bench
