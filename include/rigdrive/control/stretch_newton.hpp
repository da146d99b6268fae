#pragma once
// Stretch passes on short plays (issue 16, campaign strategy "stretch-newton"): where a
// whole-record step stalls because the error sits at a few events (a tire's flight, a bump stop)
// that no linear model of the rig represents, step through the worst of them with the rig's own
// tangent, measured by short plays of that stretch alone.
//
// propose(), while max m_i > above_tau x tau, runs one pass before the whole-record step:
//   1. the `stretches` worst stretches of the best play's error (`first_stretches` on the first
//      pass; worst_stretch.hpp), each stepped through as follows, in time order;
//   2. horizons from just before it to `horizon_tail_s` after it, every `horizon_step_s`: for each,
//      a Newton step on the error counted from `back_s` before the stretch up to the horizon,
//      GMRES right-preconditioned by Hinv, J v measured by forward differences of short plays
//      (short_play.hpp: the stretch with a lead-in, ramped in from the hold position); kept when
//      the short play of the corrected drive lowers max m_i up to the horizon, else tried once
//      at half the step. The plant is causal, so fixing the stretch from its start forward lets
//      each horizon start from the right state; the whole record's error pulls on it no more.
//   3. one more short play, `settle_s` past the last horizon, estimates the pass's response;
// then the whole-record strategy's step starts from the pass's drive and that estimate, and the
// loop plays the result in full. `between` whole-record steps follow a pass before the next one.
// A pass whose estimate is no better than its start is dropped before any full play; one whose
// full play (with the step on it) is rejected plays its drive alone next.
// Every short play goes through the rig the strategy was given, with that rig's checks: a short
// play the rig refuses ends the pass where it stands. Below the trigger the strategy is the
// whole-record one, play for play, and no short play is made (or, with mild_linear, when the
// first play is already below it, linear iteration's).

#include "rigdrive/control/iteration.hpp"
#include "rigdrive/control/rig.hpp"
#include "rigdrive/control/strategies.hpp"
#include "rigdrive/signal/filter.hpp"

#include <Eigen/Core>

#include <memory>
#include <optional>
#include <string>

namespace rigdrive::control {

struct StretchNewtonOptions {
  // The trigger: a pass only while the best play's max m_i > above_tau x tau (the loop's tau);
  // near the goal, short plays buy little that a whole-record step does not.
  double tau = 0.05;
  double above_tau = 6.0;
  int between = 1;  // whole-record steps after a pass (its own included) before the next pass
  // A record whose first play is already within the trigger is a mild one: linear iteration's
  // step (Hinv * e) is then taken throughout, as the industry does where it is fast, instead of
  // the whole-record strategy's. false: the whole-record strategy's steps on every record.
  bool mild_linear = true;
  // The loop leaves its steps alone (Strategy::sizes_its_own_steps): each pass is judged by its
  // short plays and frequency-wls adapts its ridge from every play, so a rejected play does not
  // halve every later change, the passes' included.
  bool own_steps = true;
  // When the full play of a pass's drive with the whole-record step on it was rejected, the next
  // play is the pass's drive alone: the step, not the pass, may be what made it worse.
  bool retry_pass_alone = true;
  // The stretch: the error energy smoothed over smooth_s, down to `share` of its peak.
  double smooth_s = 0.25, share = 0.1;
  // Stretches a pass, and on the first pass (worst_stretches, in time order, `gap_s` apart): where
  // the error is spread over the record (the corners rig), one stretch holds a tenth of it; where
  // one event holds it (the trailer), the first pass must go to that event alone. A stretch holding
  // less than min_stretch_share of the error energy is left out (the worst one never).
  int stretches = 6, first_stretches = 1;
  double gap_s = 3.0, min_stretch_share = 0.03;
  // Horizons from the stretch's start - horizon_lead_s to its end + horizon_tail_s.
  double horizon_step_s = 0.2, horizon_lead_s = 0.1, horizon_tail_s = 1.0;
  // The short plays: the error counted from back_s before the first horizon, lead_in_s of drive
  // before that, ramped in over ramp_s; the correction's start tapered over taper_s.
  double back_s = 0.5, lead_in_s = 1.0, ramp_s = 0.25, taper_s = 0.05;
  double settle_s = 2.0;  // the pass's closing short play runs this far past the last horizon
  int krylov = 30;           // J v measurements (short plays) per horizon, at most
  double probe_step = 0.03;  // each J v's drive step, a share of the drive's norm on the stretch
};

// Throws std::invalid_argument naming the first option out of range.
void validate(const StretchNewtonOptions& o);

class StretchNewton : public Strategy {
 public:
  // `rig`: where the short plays go (the loop's own rig, or one that journals and checks them);
  // `inverse`: Hinv *, the preconditioner; `whole`: the whole-record step (first drive too);
  // `band`: the loop's correction band, every change of the drive kept inside it.
  StretchNewton(Rig& rig, InverseFn inverse, std::unique_ptr<Strategy> whole, signal::BandPass band, StretchNewtonOptions o = {},
                Log log = {}, std::string label = "stretch-newton");
  std::string name() const override { return label_; }
  signal::TimeHistory first_drive(const signal::TimeHistory& desired) override;
  // Full plays only: the pass's short plays are its own.
  void observe(const signal::TimeHistory& drive, const signal::TimeHistory& response) override;
  signal::TimeHistory propose(const signal::TimeHistory& desired, const signal::TimeHistory& best_drive,
                              const signal::TimeHistory& best_response) override;
  ShortPlayCount short_plays() const override { return count_; }
  bool sizes_its_own_steps() const override { return o_.own_steps && !mild_; }
  int passes() const { return passes_; }

 private:
  bool run_pass(const signal::TimeHistory& desired, signal::TimeHistory& drive, signal::TimeHistory& response);

  Rig& rig_;
  InverseFn inverse_;
  LinearIteration linear_;  // the steps on a mild record (mild_linear)
  std::unique_ptr<Strategy> whole_;
  signal::BandPass band_;
  StretchNewtonOptions o_;
  Log log_;
  std::string label_;
  int whole_left_ = 0;  // whole-record steps before the next pass may run
  int proposals_ = 0;
  // The last pass that lowered the estimate: its drive, the desired response and the best play's
  // max m_i it started from, while its full play (with the whole-record step) is awaited.
  struct PassDrive {
    signal::TimeHistory drive, desired;
    double start_m = 0;
    bool played = false;  // its full play was observed
    bool retry = false;   // ... and was worse than its start: play the drive alone next
  };
  std::optional<PassDrive> pass_;
  bool mild_ = false;   // mild_linear and the first play within the trigger
  int passes_ = 0;
  ShortPlayCount count_;
};

}  // namespace rigdrive::control
