#pragma once
// The short play of a stretch (issue 16): instead of the whole record, play only the stretch
// where a response is wanted, with a lead-in of the drive before it so that the plant reaches the
// state the full play has there, ramped in from the hold position as the daemon ramps in (a
// raised cosine from 0 to the lead-in's first sample). The result is an ordinary drive, so every
// control::Rig (offline, FMU, daemon) plays it the same way, with its own checks. The plant's
// memory is short, so a few seconds of lead-in give nearly the full play's response on the
// stretch at a few seconds of rig time instead of a whole record.

#include "rigdrive/control/rig.hpp"
#include "rigdrive/signal/time_history.hpp"

#include <Eigen/Core>

namespace rigdrive::control {

// Where in a record the short play is, in the record's samples.
struct StretchWindow {
  Eigen::Index first = 0;    // the stretch's first sample
  Eigen::Index last = 0;     // one past its last
  Eigen::Index lead_in = 0;  // samples of the drive before `first` played ahead of the stretch
  Eigen::Index ramp = 0;     // samples of the ramp from the hold position to the lead-in's start
  Eigen::Index lead_in_first() const { return first - lead_in; }
  // Samples the rig plays: ramp, lead-in and stretch.
  Eigen::Index played() const { return ramp + lead_in + (last - first); }
};

// Throws std::invalid_argument naming what is wrong: an empty stretch, a stretch outside a record
// of `samples` samples, a negative ramp or lead-in, a lead-in longer than the room before the stretch.
void validate(const StretchWindow& w, Eigen::Index samples);

// The drive the rig is given: `w.ramp` samples of raised cosine from 0 up to the lead-in's first
// sample (sample 0 of the ramp is 0; the sample after it is the lead-in's first), then samples
// [lead_in_first(), last) of `drive`. Names, units and rate are the drive's.
signal::TimeHistory short_play_drive(const signal::TimeHistory& drive, const StretchWindow& w);

struct ShortPlay {
  // The response on the lead-in and the stretch: its row r is the record's row lead_in_first() + r.
  signal::TimeHistory response;
  Eigen::Index lead_in = 0;  // rows of `response` before the stretch
  double seconds = 0;        // the rig time the play took, ramp included
  // The response on [first, last).
  auto stretch() const { return response.data().bottomRows(response.samples() - lead_in); }
};

// Plays short_play_drive(drive, w) on `rig` and keeps the response after the ramp.
ShortPlay short_play(Rig& rig, const signal::TimeHistory& drive, const StretchWindow& w);

}  // namespace rigdrive::control
