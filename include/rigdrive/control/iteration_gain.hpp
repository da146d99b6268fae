#pragma once
// The industry's iteration gain, per response channel and per frequency band: the error a
// strategy is asked to correct is g_cb * (its band b of channel c's error), not the whole error.
// A full first step overshoots where the inverse model is too stiff or too soft; one gain for the
// whole drive then halves every channel for the sake of one. Here each (channel, band) cell keeps
// its own gain: it shrinks where that cell's error grew, and grows back towards `max` where it fell.
// Cells are local in time too: on a nonlinear rig the linear correction is wrong only near the
// events (a tire leaving its pad, a bump stop), and a gain for the whole record would slow the
// rest of the record for their sake.
//
// Bands are complementary raised-cosine splits of the error (signal::band_pass), and segments
// overlap by half with sin^2 windows that sum to one, so the gained error with every gain at 1 is
// the error itself.

#include "rigdrive/signal/filter.hpp"

#include <Eigen/Core>

#include <vector>

namespace rigdrive::control {

struct GainSchedule {
  double initial = 0.5;                 // every cell's gain before the first correction
  double max = 1.0;                     // a cell's gain grows back at most to this
  double grow = 1.3;                    // a cell whose error fell: g = min(max, g * grow)
  double shrink = 0.5;                  // a cell whose error grew: g = g * shrink
  double min = 1.0 / 64.0;              // the iteration stops when every gain fell below this
  std::vector<double> band_edges_hz{};  // e.g. {4, 12}: bands [0, 4], [4, 12], [12, fs/2] Hz
  double transition_hz = 1.0;           // width of the crossovers between bands
  double segment_s = 0.0;               // length of a time cell (overlapping by half); 0: the whole record
};

class IterationGain {
 public:
  // For records of `samples` x `channels` at `sample_rate_hz`.
  IterationGain(GainSchedule schedule, Eigen::Index samples, Eigen::Index channels, double sample_rate_hz);

  // sum_{b,k} w_k * g_bck * band_b(error_c): what the strategy is asked to correct.
  Eigen::MatrixXd gained(const Eigen::Ref<const Eigen::MatrixXd>& error) const;
  // RMS of each cell of a record: row b * segments + k, column c.
  Eigen::MatrixXd cell_rms(const Eigen::Ref<const Eigen::MatrixXd>& x) const;
  // After a play: `before` and `after` are cell_rms of the error of the drive corrected from and
  // of the new one. A kept play shrinks the cells that grew and grows the others; a rejected play
  // shrinks every cell, since what grew in one cell may have been caused by the step of another
  // (the rig couples channels, bands and neighbouring times).
  void update(const Eigen::MatrixXd& before, const Eigen::MatrixXd& after, bool kept);
  // Every cell's gain below schedule.min: nothing left to try.
  bool exhausted() const;
  const Eigen::MatrixXd& gains() const { return gains_; }  // as cell_rms
  Eigen::Index bands() const { return static_cast<Eigen::Index>(bands_.size()); }
  Eigen::Index segments() const { return windows_.cols(); }

 private:
  // Samples x channels per band, band b in columns [b*C, (b+1)*C).
  Eigen::MatrixXd split(const Eigen::Ref<const Eigen::MatrixXd>& error) const;

  GainSchedule schedule_;
  double sample_rate_hz_;
  std::vector<signal::BandPass> bands_;
  Eigen::MatrixXd windows_;  // samples x segments, rows sum to 1
  Eigen::MatrixXd gains_;
};

}  // namespace rigdrive::control
