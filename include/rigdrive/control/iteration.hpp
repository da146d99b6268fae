#pragma once
// Drive iteration (paper: THE CONTROL SCHEME): from a desired response a to a drive c whose
// response on the rig matches it. The loop is common to all strategies; a Strategy only says
// what the first drive is and what it would play next.
//
// The loop:
//   c_0 = BP(strategy.first_drive(a)), play, m_0 = m(a, response)
//   repeat: candidate = strategy.propose(...) from the best drive so far;
//           c = c_best + s * BP(candidate - c_best); check the drive; play; m = m(a, response)
//           if max m_i grew over the best: keep c_best, s /= 2 (said in the step's note; not
//           halved for a strategy that sizes its own steps)
//           else c becomes the best
//   until every m_i <= tau (and, when a damage band is set, every channel's pseudo-damage ratio
//   lies in it), or max_iterations plays after the first, or s < min_step.
// BP is the correction band-pass: no update outside the control band, so the drive cannot walk
// away at frequencies the responses do not see.
//
// With a gain schedule (options.gain, iteration_gain.hpp) the step is made per cell instead: the
// strategy is asked to correct the gained error g o e (per response channel, band and time
// segment), i.e. to reach best_response + g o e; a play is kept when max m_i fell, and each cell's
// gain shrinks where its error grew and grows back where it fell (a rejected play shrinks all).
// One channel's overshoot then slows that channel and that stretch of the record, not the whole
// drive, and the gain recovers after an overshoot.

#include "rigdrive/control/iteration_gain.hpp"
#include "rigdrive/control/rig.hpp"
#include "rigdrive/signal/filter.hpp"
#include "rigdrive/signal/time_history.hpp"

#include <functional>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace rigdrive::control {

// Plays of part of the record that a strategy makes itself between two of the loop's plays
// (short plays of a stretch, short_play.hpp), counted so that their rig time is shown.
struct ShortPlayCount {
  int plays = 0;
  double seconds = 0;       // rig time, ramps included
  double wall_seconds = 0;  // how long the rig took to answer them (not the strategy's computation)
};

class Strategy {
 public:
  virtual ~Strategy() = default;
  virtual std::string name() const = 0;
  virtual signal::TimeHistory first_drive(const signal::TimeHistory& desired) = 0;
  // Every play is shown to the strategy, accepted or not (observe-adapt learns from all of them).
  virtual void observe(const signal::TimeHistory& /*drive*/, const signal::TimeHistory& /*response*/) {}
  // The drive it would play next, given the best drive so far and its response.
  virtual signal::TimeHistory propose(const signal::TimeHistory& desired, const signal::TimeHistory& best_drive,
                                      const signal::TimeHistory& best_response) = 0;
  // Its short plays so far (most strategies make none).
  virtual ShortPlayCount short_plays() const { return {}; }
  // True: the strategy sizes its own steps (checks them before proposing, and learns from a
  // rejected play through observe()), so the loop does not halve its step after a rejected play.
  virtual bool sizes_its_own_steps() const { return false; }
};

// Maps a response (error) to a drive (correction): Hinv *, as the FIR or the FRF baseline.
using InverseFn = std::function<signal::TimeHistory(const signal::TimeHistory&)>;

// The industry method, eq. (7): c_{i+1} = c_i + w o (Hinv * e_i), e_i = a - response_i.
class LinearIteration : public Strategy {
 public:
  // `weights` per drive channel (empty: all 1).
  LinearIteration(InverseFn inverse, Eigen::VectorXd weights = {}, std::string label = "linear");
  std::string name() const override { return label_; }
  signal::TimeHistory first_drive(const signal::TimeHistory& desired) override;
  signal::TimeHistory propose(const signal::TimeHistory& desired, const signal::TimeHistory& best_drive,
                              const signal::TimeHistory& best_response) override;

 private:
  InverseFn inverse_;
  Eigen::VectorXd weights_;
  std::string label_;
};

struct IterationOptions {
  int max_iterations = 10;  // plays after the first drive
  double tau = 0.05;        // converged when every m_i <= tau
  signal::BandPass correction_band;  // {0, 0}: no band limit
  double min_step = 1.0 / 16.0;
  // The rig's pre-play check of every drive: returns why the drive must not play, or nullopt.
  // On a real rig this is the daemon's arming check (rig/drive_check.hpp: stroke, velocity,
  // acceleration, NaN/Inf, ramps, bus load), so iteration and daemon refuse the same drives.
  // Empty: not checked (offline what-if studies).
  std::function<std::optional<std::string>(const signal::TimeHistory&)> check_drive;
  // What the campaign's limit policy makes of a drive before the check (clip it, or replace it
  // by the best drive within the actuators' limits); the step records the drive that played.
  // Empty: the drive plays as computed.
  std::function<signal::TimeHistory(const signal::TimeHistory&)> limit_drive;
  // Per-channel, per-band iteration gains (see the top of this file); empty: full steps, one step
  // size for the whole drive, kept on max m_i.
  std::optional<GainSchedule> gain;
  // Every step carries each channel's pseudo-damage ratio achieved / desired (rainflow per ASTM
  // E1049-85, signal/damage.hpp) at this Basquin exponent, beside m_i.
  double damage_exponent = 5.0;
  // When set ({low, high}), convergence also needs every damage ratio within [low, high]: a
  // durability sign-off (e.g. 0.8-1.25 at b = 5).
  std::optional<std::pair<double, double>> damage_band;
  // true: a drive refused after the first (by check_drive, limit_drive or the rig) ends the
  // iteration at the best drive so far, the refusal in the result (a campaign then goes on with
  // its next strategy); false: DriveRefused is thrown. A refused first drive always throws: there
  // is no drive to stop at.
  bool stop_when_refused = false;
};

// Thrown when a drive fails the rig's check; nothing was played.
class DriveRefused : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct IterationStep {
  int iteration = 0;  // 0: the first drive
  signal::TimeHistory drive;
  signal::TimeHistory response;
  Eigen::VectorXd error_ratio;  // m_i per response channel
  Eigen::VectorXd damage_ratio; // pseudo-damage achieved / desired per channel, at damage_exponent
  double damage_exponent = 0.0; // the b of damage_ratio (IterationOptions::damage_exponent)
  double step = 1.0;            // s the drive was made with (with a gain schedule: the largest gain)
  bool accepted = true;         // false: its error grew, the best drive was kept
  double seconds_computing = 0.0;  // the strategy's time for this drive (first_drive/propose + observe of the last play), its short plays not counted
  ShortPlayCount short_plays;      // the short plays the strategy made for this drive (rig time, not computation)
  std::string note;
  double max_error_ratio() const { return error_ratio.size() ? error_ratio.maxCoeff() : 0.0; }
};

struct IterationResult {
  std::string strategy;
  std::vector<IterationStep> steps;
  std::size_t best = 0;  // index into steps
  bool converged = false;
  std::string stop_reason;
  std::string refusal;  // why a drive was refused, when that ended the iteration (stop_when_refused)
  const IterationStep& best_step() const { return steps.at(best); }
};

using IterationProgress = std::function<void(const IterationStep&)>;

IterationResult iterate(Rig& rig, Strategy& strategy, const signal::TimeHistory& desired, const IterationOptions& options,
                        const IterationProgress& progress = {});

}  // namespace rigdrive::control
