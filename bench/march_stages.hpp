#pragma once
// Time-marching (issue 16, `<strategy>@march`): the drive converged window by window in time
// order, each window on short plays only, the drive before it frozen. The plant's memory is
// short, so a short play of the window with a lead-in judges a proposal nearly as a full play
// would, and each window starts from the state the converged past leaves, as @event's path out of
// the trailer's basin did. Full plays only for the first drive and after each pass over the record.

#include "short_play.hpp"
#include "staged_iteration.hpp"

#include "rigdrive/control/iteration.hpp"
#include "rigdrive/signal/time_history.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>

namespace rigdrive::bench {

// Window k = [k hop, k hop + window). Its error counted there (rising over `overlap_s` before it),
// the drive changed on [start - back_s, end) only (rising over back_s: Hinv is acausal, so a
// correction reaches back, but the frozen past is barely touched), judged by a short play from
// back_s + lead_s before the start. At most `proposals` per window; the next window once the
// window's m_i is <= tau, or a proposal after the first (whose before is measured only with it)
// was accepted but took less than `stall` off it, or two
// were refused. A window whose m_i is already <= tau (from the last full play) is skipped.
// `escalate` > 0 (oracle-rig@march): where the cheap step leaves a window above `escalate_above`,
// up to that many Newton-Krylov proposals there (Stage::window_from_s set: J v from short plays),
// ended by the same rules; the cheap step is the one the oracle is paired with (probe_whole).
// `escalate_step_s` > 0: those proposals step the window's end from its start by this much each
// (as @event's horizons step through an event), one a horizon, until the window's end.
struct MarchOptions {
  double window_s = 1.0, hop_s = 1.0, overlap_s = 0.2, back_s = 0.5, lead_s = 1.0, ramp_s = 0.25, stall = 0.02, tau = 0.005;
  int proposals = 3, escalate = 0;
  double escalate_above = 0.1, escalate_step_s = 0.0;
};

inline StageFn march_stages(const signal::TimeHistory& target, const MarchOptions& o) {
  struct State {
    int window = -1, in_window = 0, refused = 0, pass = 0;
    double m_last = 0;
    bool pass_end = false, expensive = false;
  };
  auto st = std::make_shared<State>();
  const double fs = target.sample_rate();
  const Eigen::Index n = target.samples();
  const auto samples = [fs](double s) { return static_cast<Eigen::Index>(std::lround(s * fs)); };
  const Eigen::Index hop = std::max<Eigen::Index>(1, samples(o.hop_s)), len = std::max<Eigen::Index>(1, samples(o.window_s));
  const Eigen::Index overlap = samples(o.overlap_s), back = samples(o.back_s), lead = samples(o.lead_s), ramp = samples(o.ramp_s);
  const int count = static_cast<int>((n - 1) / hop) + 1;
  const Eigen::Index grow = samples(o.escalate_step_s);
  const int horizons = grow > 0 ? static_cast<int>((len + grow - 1) / grow) : 0;
  const auto weight = [=](int k) {
    const Eigen::Index a = k * hop;
    return window_mask(n, a - overlap, std::min(n, a + len), std::max<Eigen::Index>(1, overlap));
  };
  const auto window_m = [=](int k, const control::IterationStep& s) {
    return weighted_error_ratio(target.data(), s.response.data(), weight(k)).maxCoeff();
  };
  return [=](int proposal, const control::IterationStep&, const control::IterationStep& current) {
    State& s = *st;
    if (s.pass_end) {  // the pass's drive has had its full play: start again at the record's start
      s.pass_end = false;
      s.window = -1;
      ++s.pass;
    }
    bool next = s.window < 0;
    if (!next) {
      const double m = window_m(s.window, current);
      const bool accepted = current.iteration == proposal - 1;
      if (!accepted) ++s.refused;
      if (s.expensive && horizons > 0) {  // stepping the horizon: each horizon's own m_i is not the window's
        next = s.in_window >= horizons || s.refused >= 2;
      } else {
        next = m <= o.tau || s.in_window >= (s.expensive ? o.escalate : o.proposals) || s.refused >= 2 ||
               (accepted && s.in_window >= 2 && m > (1.0 - o.stall) * s.m_last);
      }
      s.m_last = m;
      if (next && !s.expensive && o.escalate > 0 && m > o.escalate_above) {  // the cheap step stalled here
        next = false;
        s.expensive = true;
        s.in_window = 0;
        s.refused = 0;
      }
    }
    if (next) {
      do {
        ++s.window;
      } while (s.window < count && window_m(s.window, current) <= o.tau);
      if (s.window >= count) {
        s.pass_end = true;
        std::printf("      march: pass %d done\n", s.pass + 1);
        Stage end{target, {}, "pass played"};
        end.play_only = true;
        return end;
      }
      s.in_window = 0;
      s.refused = 0;
      s.expensive = false;
    }
    ++s.in_window;
    const Eigen::Index a = s.window * hop;
    const Eigen::Index b = std::min(n, s.expensive && horizons > 0 ? a + std::min<Eigen::Index>(len, s.in_window * grow) : a + len);
    char label[48];
    std::snprintf(label, sizeof label, "W %.1f s%s %.1f", static_cast<double>(a) / fs, s.expensive ? " NK to" : " to", static_cast<double>(b) / fs);
    Stage stage{target, window_mask(n, a - overlap, b, std::max<Eigen::Index>(1, overlap)), label};
    if (s.expensive) stage.window_from_s = static_cast<double>(a) / fs;
    const Eigen::Index from = std::max<Eigen::Index>(0, a - back);
    stage.short_window = ShortWindow{from - lead, from, b, ramp};
    stage.correction_mask = window_mask(n, a - back, b, std::max<Eigen::Index>(1, back));
    return stage;
  };
}

}  // namespace rigdrive::bench
