#pragma once
// @event with several stretches a pass (issue 16, the corners rig): there the stalled error is
// spread over the record, so one worst stretch per pass reaches a tenth of it. A pass here steps
// the horizon through the k worst disjoint stretches of the current drive's error, in time order,
// each with its own horizons and short-play window, before the pass's whole-record proposals.
// Between two stretches staged_iterate estimates the first one's settling by a short play, as at
// the pass's end.

#include "staged_iteration.hpp"

#include "rigdrive/signal/metrics.hpp"
#include "rigdrive/signal/time_history.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <cstdio>
#include <memory>
#include <utility>
#include <vector>

namespace rigdrive::bench {

// The per-sample error energy that picks the stretches, smoothed over `smooth_s`: every channel
// over its target's mean square, or (`worst_channel`) only the channel with the max m_i, whose
// error decides max m_i.
inline Eigen::VectorXd smoothed_error_energy(const signal::TimeHistory& target, const signal::TimeHistory& response, double smooth_s,
                                             bool worst_channel) {
  const double fs = target.sample_rate();
  Eigen::MatrixXd e = (target.data() - response.data()) * signal::rms(target).cwiseInverse().asDiagonal();
  if (worst_channel) {
    Eigen::Index worst = 0;
    signal::rms_error_ratio(target, response).maxCoeff(&worst);
    const Eigen::VectorXd keep = e.col(worst);
    e = keep;
  }
  const Eigen::VectorXd energy = e.rowwise().squaredNorm();
  const Eigen::Index n = energy.size(), half = std::max<Eigen::Index>(1, static_cast<Eigen::Index>(0.5 * smooth_s * fs));
  Eigen::VectorXd smooth(n);
  for (Eigen::Index t = 0; t < n; ++t) {
    const Eigen::Index a = std::max<Eigen::Index>(0, t - half), b = std::min(n, t + half + 1);
    smooth[t] = energy.segment(a, b - a).mean();
  }
  return smooth;
}

// Up to k stretches [from, to) s, as worst_stretch finds one (from the peak back and forth to
// where the smoothed energy falls below `share` of that peak), each next one from the highest
// peak outside the stretches found so far widened by `gap_s` either side (so that one stretch's
// lead-in and settling do not run into another's), sorted by time. `max_s` > 0: a stretch is cut
// to at most that long about its peak (each horizon costs the same short plays, and a long
// stretch has many).
inline std::vector<std::pair<double, double>> worst_stretches(const Eigen::VectorXd& smooth, double fs, int k, double share, double gap_s,
                                                              double max_s = 0) {
  const Eigen::Index n = smooth.size(), gap = static_cast<Eigen::Index>(gap_s * fs), half = static_cast<Eigen::Index>(0.5 * max_s * fs);
  std::vector<bool> taken(static_cast<std::size_t>(n), false);
  std::vector<std::pair<double, double>> out;
  for (int i = 0; i < k; ++i) {
    Eigen::Index peak = -1;
    for (Eigen::Index t = 0; t < n; ++t) {
      if (!taken[static_cast<std::size_t>(t)] && (peak < 0 || smooth[t] > smooth[peak])) peak = t;
    }
    if (peak < 0 || !(smooth[peak] > 0)) break;
    Eigen::Index from = peak, to = peak;
    while (from > 0 && !taken[static_cast<std::size_t>(from - 1)] && smooth[from - 1] >= share * smooth[peak]) --from;
    while (to + 1 < n && !taken[static_cast<std::size_t>(to + 1)] && smooth[to + 1] >= share * smooth[peak]) ++to;
    if (half > 0) {
      from = std::max(from, peak - half);
      to = std::min(to, peak + half);
    }
    for (Eigen::Index t = std::max<Eigen::Index>(0, from - gap); t < std::min(n, to + 1 + gap); ++t) taken[static_cast<std::size_t>(t)] = true;
    out.emplace_back(static_cast<double>(from) / fs, static_cast<double>(to + 1) / fs);
  }
  std::sort(out.begin(), out.end());
  return out;
}

// event_horizon_stages with `stretches` stretches a pass (EventHorizonOptions as there; `gap_s`
// between stretches, `max_s` as in worst_stretches, `worst_channel` as in smoothed_error_energy). Every horizon carries its
// stretch's start (the short probe's window); a refused horizon is tried once more. `horizons` > 0:
// that many horizons a stretch, evenly spaced up to its end + tail_s, instead of one every
// step_s (each horizon is a Newton step on short plays, so they are the pass's cost); `repeat`:
// each horizon proposed that many times in a row; `min_stretch_share`: a stretch holding less of
// the error energy than that is left out of the pass; `first_stretches` > 0: the first pass over
// that many stretches only (the trailer's first pass must go to its one event alone).
struct MultiEventOptions {
  EventHorizonOptions event;
  int stretches = 2;
  double gap_s = 3.0;
  bool worst_channel = false;
  double max_s = 0;
  int horizons = 0, repeat = 1;
  double min_stretch_share = 0;
  int first_stretches = 0;
};
inline StageFn multi_event_stages(const signal::TimeHistory& target, const MultiEventOptions& o) {
  struct Horizon {
    double h, from;
  };
  auto horizons = std::make_shared<std::vector<Horizon>>();
  auto next = std::make_shared<std::size_t>(0);
  auto whole_left = std::make_shared<int>(o.event.plain);
  auto retried = std::make_shared<bool>(false);
  auto passes = std::make_shared<int>(0);
  const int between = std::max(1, o.event.between);
  return [=](int proposal, const control::IterationStep&, const control::IterationStep& current) {
    const double fs = target.sample_rate();
    auto stage = [&](const Horizon& z) {
      char label[48];
      std::snprintf(label, sizeof label, "T %.2f s", z.h);
      return Stage{target, horizon_weight(target.samples(), fs, z.h, 0.0), label, z.from};
    };
    if (*whole_left <= 0 && *next >= horizons->size()) {  // a new pass: find the stretches
      const int k = *passes == 0 && o.first_stretches > 0 ? o.first_stretches : o.stretches;
      const auto found =
          worst_stretches(smoothed_error_energy(target, current.response, o.event.smooth_s, o.worst_channel), fs, k, o.event.share, o.gap_s, o.max_s);
      const Eigen::MatrixXd e = (target.data() - current.response.data()) * signal::rms(target).cwiseInverse().asDiagonal();
      horizons->clear();
      double held = 0;
      std::printf("      event horizon, %zu stretches:", found.size());
      for (const auto& [from, to] : found) {
        const auto a = static_cast<Eigen::Index>(from * fs), b = static_cast<Eigen::Index>(to * fs);
        const double share = e.middleRows(a, b - a).squaredNorm() / e.squaredNorm();
        std::printf(" %.2f-%.2f s (%.1f %%%s)", from, to, 100.0 * share, share < o.min_stretch_share ? ", left out" : "");
        if (share < o.min_stretch_share) continue;
        held += share;
        const double start = std::max(o.event.step_s, from - o.event.lead_s);
        std::vector<double> hs;
        if (o.horizons > 0) {
          for (int j = 1; j <= o.horizons; ++j) hs.push_back(start + (to + o.event.tail_s - start) * j / o.horizons);
        } else {
          for (double h = start; h < to + o.event.tail_s + 1e-9; h += o.event.step_s) hs.push_back(h);
        }
        // Horizons past the record's end are one (the whole record), proposed once.
        for (double& h : hs) h = std::min(h, target.duration());
        hs.erase(std::unique(hs.begin(), hs.end()), hs.end());
        for (double h : hs) {
          for (int r = 0; r < std::max(1, o.repeat); ++r) horizons->push_back({h, start});
        }
      }
      *next = 0;
      const bool share_low = held < o.event.min_share, near_goal = current.max_error_ratio() <= o.event.min_max_m;
      std::printf("; %.1f %% of the error energy, %zu horizons%s\n", 100.0 * held, horizons->size(),
                  share_low ? ": below event_min_share, not stepped" : near_goal ? ": max m_i below event_above_tau x tau, not stepped" : "");
      if (share_low || near_goal || horizons->empty()) {
        horizons->clear();
        *whole_left = between - 1;
        return Stage{target, {}, "whole"};
      }
      ++*passes;
    }
    const bool refused = *next > 0 && *next <= horizons->size() && current.iteration != proposal - 1;
    if (refused && !*retried && (*next < horizons->size() || *whole_left == between)) {
      *retried = true;
      return stage((*horizons)[*next - 1]);
    }
    *retried = false;
    if (*next < horizons->size()) {
      const Horizon z = (*horizons)[(*next)++];
      if (*next == horizons->size()) *whole_left = between;
      return stage(z);
    }
    --*whole_left;
    return Stage{target, {}, "whole"};
  };
}

}  // namespace rigdrive::bench
