#pragma once
// Where a stalled drive's error lives, event by event (bench_composite_iteration events=1): a
// few events each in its own local basin call for event-local remedies, an error spread over
// the record for whole-record ones (time horizon, homotopy). The events are the road's bumps and
// potholes, found as where the road differs from the same road without them, and the target's
// flights away from them; each gets a window, overlapping windows merge.

#include "contact_map.hpp"

#include "rigdrive/campaign/road_target.hpp"
#include "rigdrive/signal/time_history.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <string>
#include <vector>

namespace rigdrive::bench {

struct EventWindow {
  Eigen::Index first, last;  // samples [first, last)
  std::string what;
};

// The road's events with `before_s` / `after_s` around each (the response rings on after it),
// then the target's flights (target_off) outside them, merged where they overlap.
inline std::vector<EventWindow> road_event_windows(const campaign::RoadSpec& spec, Eigen::Index actuators,
                                                   const std::vector<bool>& target_off, double before_s, double after_s) {
  campaign::RoadSpec plain = spec;
  plain.bumps = 0;
  const Eigen::MatrixXd diff = campaign::road_drive(spec, actuators).data() - campaign::road_drive(plain, actuators).data();
  const double fs = spec.sample_rate_hz;
  const auto before = static_cast<Eigen::Index>(before_s * fs), after = static_cast<Eigen::Index>(after_s * fs);
  const Eigen::Index n = diff.rows();
  std::vector<EventWindow> raw;
  for (Eigen::Index t = 0; t < n;) {
    if (diff.row(t).cwiseAbs().maxCoeff() < 1e-12) {
      ++t;
      continue;
    }
    const Eigen::Index start = t;
    while (t < n && diff.row(t).cwiseAbs().maxCoeff() >= 1e-12) ++t;
    // Which actuators, and up (bump) or down (pothole).
    std::string sides;
    double sum = 0;
    for (Eigen::Index a = 0; a < actuators; ++a) {
      if (diff.col(a).segment(start, t - start).cwiseAbs().maxCoeff() >= 1e-12) sides += std::to_string(a + 1);
      sum += diff.col(a).segment(start, t - start).sum();
    }
    raw.push_back({std::max<Eigen::Index>(0, start - before), std::min(n, t + after),
                   std::string(sum > 0 ? "bump" : "pothole") + "@" + sides});
  }
  auto covered = [&](Eigen::Index t) {
    return std::any_of(raw.begin(), raw.end(), [&](const EventWindow& w) { return t >= w.first && t < w.last; });
  };
  for (Eigen::Index t = 0; t < n; ++t) {
    if (!target_off[static_cast<std::size_t>(t)] || covered(t)) continue;
    Eigen::Index end = t;  // a flight: off samples with gaps below 0.1 s
    for (Eigen::Index u = t; u < n && u - end < static_cast<Eigen::Index>(0.1 * fs); ++u) {
      if (target_off[static_cast<std::size_t>(u)]) end = u;
    }
    raw.push_back({std::max<Eigen::Index>(0, t - before), std::min(n, end + 1 + after), "flight"});
    t = end;
  }
  std::sort(raw.begin(), raw.end(), [](const EventWindow& x, const EventWindow& y) { return x.first < y.first; });
  std::vector<EventWindow> merged;
  for (const auto& w : raw) {
    if (!merged.empty() && w.first <= merged.back().last) {
      merged.back().last = std::max(merged.back().last, w.last);
      merged.back().what += "+" + w.what;
    } else {
      merged.push_back(w);
    }
  }
  return merged;
}

// Per window: its share of the error energy and of the time, its own max m_i (error and target
// rms inside it), the flight samples of target and drive in it and how many differ, and the rms
// of u - u* there per drive channel; then the same for everything outside the windows, and how
// much of the error the largest windows hold.
inline void print_event_residual(const std::string& label, const std::vector<EventWindow>& windows, const signal::TimeHistory& target,
                                 const signal::TimeHistory& response, const signal::TimeHistory& drive, const signal::TimeHistory& known,
                                 const std::vector<bool>& target_off, const std::vector<bool>& drive_off) {
  const double fs = target.sample_rate();
  const Eigen::MatrixXd e = target.data() - response.data(), du = drive.data() - known.data();
  const double total = e.squaredNorm();
  std::vector<bool> inside(static_cast<std::size_t>(e.rows()), false);
  auto describe = [&](const std::vector<Eigen::Index>& rows, const char* name, double t0, double t1) {
    double energy = 0;
    Eigen::VectorXd es = Eigen::VectorXd::Zero(e.cols()), as = Eigen::VectorXd::Zero(e.cols()), us = Eigen::VectorXd::Zero(du.cols());
    long in_target = 0, in_drive = 0, differ = 0;
    for (Eigen::Index t : rows) {
      energy += e.row(t).squaredNorm();
      es += e.row(t).transpose().cwiseAbs2();
      as += target.data().row(t).transpose().cwiseAbs2();
      us += du.row(t).transpose().cwiseAbs2();
      const bool a = target_off[static_cast<std::size_t>(t)], b = drive_off[static_cast<std::size_t>(t)];
      in_target += a;
      in_drive += b;
      differ += a != b;
    }
    const double local = (es.array() / as.array()).sqrt().maxCoeff();
    Eigen::VectorXd mean = Eigen::VectorXd::Zero(du.cols());
    for (Eigen::Index t : rows) mean += du.row(t).transpose();
    mean /= static_cast<double>(rows.size());
    std::printf("      %6.2f-%6.2f s  error %5.1f %% in %4.1f %% of the time  local max m_i %.3f  flights target/drive/differ %3ld/%3ld/%3ld  rms u-u* [mm]",
                t0, t1, 100.0 * energy / total, 100.0 * static_cast<double>(rows.size()) / static_cast<double>(e.rows()), local,
                in_target, in_drive, differ);
    for (Eigen::Index ch = 0; ch < du.cols(); ++ch) std::printf(" %.1f", 1e3 * std::sqrt(us[ch] / static_cast<double>(rows.size())));
    std::printf(" (mean");
    for (Eigen::Index ch = 0; ch < du.cols(); ++ch) std::printf(" %+.1f", 1e3 * mean[ch]);
    std::printf(")");
    std::printf("  %s\n", name);
    return energy / total;
  };
  std::printf("    %-20s the error by event window:\n", label.c_str());
  std::vector<double> shares;
  for (const auto& w : windows) {
    std::vector<Eigen::Index> rows(static_cast<std::size_t>(w.last - w.first));
    std::iota(rows.begin(), rows.end(), w.first);
    for (Eigen::Index t : rows) inside[static_cast<std::size_t>(t)] = true;
    shares.push_back(describe(rows, w.what.c_str(), static_cast<double>(w.first) / fs, static_cast<double>(w.last) / fs));
  }
  std::vector<Eigen::Index> rest;
  for (Eigen::Index t = 0; t < e.rows(); ++t) {
    if (!inside[static_cast<std::size_t>(t)]) rest.push_back(t);
  }
  if (!rest.empty()) describe(rest, "elsewhere", 0.0, static_cast<double>(e.rows()) / fs);
  // max m_i with the error of the window that holds most of it taken out: what fixing that one
  // event alone would leave, if the rest stayed as it is.
  if (!shares.empty()) {
    const auto top = static_cast<std::size_t>(std::max_element(shares.begin(), shares.end()) - shares.begin());
    Eigen::MatrixXd rest_e = e;
    rest_e.middleRows(windows[top].first, windows[top].last - windows[top].first).setZero();
    const Eigen::VectorXd m = (rest_e.colwise().norm().array() / target.data().colwise().norm().array()).matrix().transpose();
    std::printf("    %-20s without the error of %.2f-%.2f s (%s): max m_i %.4f, against %.4f with it\n", "",
                static_cast<double>(windows[top].first) / fs, static_cast<double>(windows[top].last) / fs, windows[top].what.c_str(),
                m.maxCoeff(), (e.colwise().norm().array() / target.data().colwise().norm().array()).maxCoeff());
  }
  std::sort(shares.rbegin(), shares.rend());
  double top3 = 0, top5 = 0, all = 0;
  for (std::size_t i = 0; i < shares.size(); ++i) {
    if (i < 3) top3 += shares[i];
    if (i < 5) top5 += shares[i];
    all += shares[i];
  }
  std::printf("    %-20s %zu windows hold %.1f %% of the error in %.1f %% of the time; the largest 3: %.1f %%, 5: %.1f %%\n", "",
              windows.size(), 100 * all, 100.0 * static_cast<double>(e.rows() - static_cast<Eigen::Index>(rest.size())) / static_cast<double>(e.rows()),
              100 * top3, 100 * top5);
}

// The samples of one stretch (bench dump_window=from,to), every `stride`-th: per drive channel the
// known drive u*, the first and the best drive [mm], per response the target and the best drive's
// response, and per tire whether it is off its pad in the target (T) and under the best drive (D).
inline void print_window_samples(double from_s, double to_s, int stride, const signal::TimeHistory& target,
                                 const signal::TimeHistory& response, const signal::TimeHistory& known, const signal::TimeHistory& first,
                                 const signal::TimeHistory& best, const Eigen::MatrixXd& target_flight, const Eigen::MatrixXd& best_flight) {
  const double fs = target.sample_rate();
  std::printf("      %7s", "t [s]");
  for (Eigen::Index ch = 0; ch < known.channels(); ++ch) std::printf("  u*%-2ld  first%-2ld best%-2ld", static_cast<long>(ch + 1), static_cast<long>(ch + 1), static_cast<long>(ch + 1));
  for (Eigen::Index ch = 0; ch < target.channels(); ++ch) std::printf("   y*%-2ld    y%-2ld", static_cast<long>(ch + 1), static_cast<long>(ch + 1));
  std::printf("  off T/D\n");
  const auto a = static_cast<Eigen::Index>(from_s * fs), b = std::min(target.samples(), static_cast<Eigen::Index>(to_s * fs));
  for (Eigen::Index t = std::max<Eigen::Index>(0, a); t < b; t += stride) {
    std::printf("      %7.3f", static_cast<double>(t) / fs);
    for (Eigen::Index ch = 0; ch < known.channels(); ++ch) std::printf(" %6.1f %6.1f %6.1f", 1e3 * known(t, ch), 1e3 * first(t, ch), 1e3 * best(t, ch));
    for (Eigen::Index ch = 0; ch < target.channels(); ++ch) std::printf(" %6.1f %6.1f", target(t, ch), response(t, ch));
    std::printf("  ");
    for (Eigen::Index ch = 0; ch < target_flight.cols(); ++ch) std::printf("%c%c ", target_flight(t, ch) > 0 ? 'T' : '.', best_flight(t, ch) > 0 ? 'D' : '.');
    std::printf("\n");
  }
}

}  // namespace rigdrive::bench
