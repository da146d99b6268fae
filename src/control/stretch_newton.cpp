#include "rigdrive/control/stretch_newton.hpp"

#include "rigdrive/control/gmres.hpp"
#include "rigdrive/control/short_play.hpp"
#include "rigdrive/control/worst_stretch.hpp"
#include "rigdrive/signal/metrics.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <stdexcept>
#include <utility>
#include <vector>

namespace rigdrive::control {

namespace {

Eigen::Index samples_in(double seconds, double fs) { return static_cast<Eigen::Index>(std::lround(seconds * fs)); }

// 0 before `from`, a raised cosine up to 1 over `edge` samples, 1 up to `end`, 0 from there: the
// correction kept on the counted rows, its start smooth so that it does not kick the rig.
Eigen::VectorXd stretch_mask(Eigen::Index samples, Eigen::Index from, Eigen::Index end, Eigen::Index edge) {
  Eigen::VectorXd m = Eigen::VectorXd::Zero(samples);
  for (Eigen::Index t = std::max<Eigen::Index>(0, from); t < std::min(samples, end); ++t) {
    const Eigen::Index in = t - from;
    m[t] = in >= edge ? 1.0 : 0.5 * (1.0 - std::cos(std::numbers::pi * static_cast<double>(in + 1) / static_cast<double>(edge + 1)));
  }
  return m;
}

// max over channels of the error ratio on rows [0, end): what a horizon's step is judged by.
double max_m_up_to(const Eigen::MatrixXd& desired, const Eigen::MatrixXd& response, Eigen::Index end) {
  return signal::rms_error_ratio(desired.topRows(end), response.topRows(end)).maxCoeff();
}

std::string text(const char* format, auto... values) {
  char line[256];
  std::snprintf(line, sizeof line, format, values...);
  return line;
}

}  // namespace

void validate(const StretchNewtonOptions& o) {
  auto need = [](bool ok, const char* what) {
    if (!ok) throw std::invalid_argument(std::string("stretch-newton: ") + what);
  };
  need(o.tau > 0 && std::isfinite(o.tau), "tau must be > 0");
  need(o.above_tau >= 0 && std::isfinite(o.above_tau), "above_tau must be >= 0");
  need(o.between >= 1, "between must be >= 1");
  need(o.smooth_s > 0, "smooth_s must be > 0");
  need(o.stretches >= 1 && o.first_stretches >= 1, "stretches and first_stretches must be >= 1");
  need(o.gap_s >= 0 && o.min_stretch_share >= 0 && o.min_stretch_share < 1, "gap_s must be >= 0 and min_stretch_share in [0, 1)");
  need(o.share > 0 && o.share < 1, "share must lie in (0, 1)");
  need(o.horizon_step_s > 0, "horizon_step_s must be > 0");
  need(o.horizon_lead_s >= 0 && o.horizon_tail_s >= 0, "horizon_lead_s and horizon_tail_s must be >= 0");
  need(o.back_s >= 0 && o.lead_in_s >= 0 && o.settle_s >= 0 && o.taper_s >= 0, "back_s, lead_in_s, settle_s and taper_s must be >= 0");
  need(o.ramp_s > 0, "ramp_s must be > 0 (a short play starts from the hold position)");
  need(o.krylov >= 1, "krylov must be >= 1");
  need(o.probe_step > 0 && o.probe_step < 1, "probe_step must lie in (0, 1)");
}

StretchNewton::StretchNewton(Rig& rig, InverseFn inverse, std::unique_ptr<Strategy> whole, signal::BandPass band,
                             StretchNewtonOptions o, Log log, std::string label)
    : rig_(rig), inverse_(std::move(inverse)), linear_(inverse_), whole_(std::move(whole)), band_(band), o_(o), log_(std::move(log)),
      label_(std::move(label)) {
  validate(o_);
  if (!whole_) throw std::invalid_argument("stretch-newton: needs a whole-record strategy");
}

signal::TimeHistory StretchNewton::first_drive(const signal::TimeHistory& desired) { return whole_->first_drive(desired); }

void StretchNewton::observe(const signal::TimeHistory& drive, const signal::TimeHistory& response) {
  whole_->observe(drive, response);
  if (pass_ && !pass_->played) {
    pass_->played = true;
    const double m = signal::rms_error_ratio(pass_->desired, response).maxCoeff();
    pass_->retry = o_.retry_pass_alone && m > pass_->start_m;
  }
}

signal::TimeHistory StretchNewton::propose(const signal::TimeHistory& desired, const signal::TimeHistory& best_drive,
                                           const signal::TimeHistory& best_response) {
  const double worst = signal::rms_error_ratio(desired, best_response).maxCoeff();
  if (proposals_++ == 0 && o_.mild_linear && !(worst > o_.above_tau * o_.tau)) {
    mild_ = true;
    if (log_) log_(text("the first play's max m_i %.4f is within %g x tau: a mild record, linear iteration's steps", worst, o_.above_tau));
  }
  if (mild_) return linear_.propose(desired, best_drive, best_response);
  if (pass_ && pass_->retry) {
    signal::TimeHistory alone = std::move(pass_->drive);
    pass_.reset();
    if (log_) log_("the pass's drive with the whole-record step played worse than the pass's start: its drive alone");
    return alone;
  }
  pass_.reset();
  if (whole_left_ > 0) {
    --whole_left_;
    return whole_->propose(desired, best_drive, best_response);
  }
  whole_left_ = o_.between - 1;
  if (!(worst > o_.above_tau * o_.tau)) {
    if (log_) log_(text("max m_i %.4f is within %g x tau: no stretch pass", worst, o_.above_tau));
    return whole_->propose(desired, best_drive, best_response);
  }
  signal::TimeHistory drive = best_drive, response = best_response;
  if (run_pass(desired, drive, response)) pass_ = PassDrive{drive, desired, worst};
  return whole_->propose(desired, drive, response);
}

// One pass (the top of stretch_newton.hpp), from `drive` and its full play's `response`; both
// end as the pass leaves them, the response estimated by short plays where the drive changed.
// False: the pass did not lower the estimate, and both are as they were.
bool StretchNewton::run_pass(const signal::TimeHistory& desired, signal::TimeHistory& drive, signal::TimeHistory& response) {
  const double fs = desired.sample_rate();
  const Eigen::Index n = desired.samples();
  const int count = passes_ == 0 ? o_.first_stretches : o_.stretches;
  std::vector<ErrorStretch> stretches = worst_stretches(desired, response, o_.smooth_s, o_.share, count, o_.gap_s);
  // A stretch holding too little of the error is not worth its short plays; the worst one always is.
  const ErrorStretch worst = *std::max_element(stretches.begin(), stretches.end(),
                                               [](const ErrorStretch& x, const ErrorStretch& y) { return x.share < y.share; });
  std::erase_if(stretches, [&](const ErrorStretch& x) { return x.share < o_.min_stretch_share && x.first != worst.first; });
  ++passes_;
  const double before = signal::rms_error_ratio(desired, response).maxCoeff();
  const signal::TimeHistory start_drive = drive, start_response = response;
  if (log_) {
    std::string where;
    double held = 0;
    for (const auto& x : stretches) {
      where += text("%s%.2f-%.2f s (%.1f %%)", where.empty() ? "" : ", ", static_cast<double>(x.first) / fs, static_cast<double>(x.last) / fs,
                    100.0 * x.share);
      held += x.share;
    }
    log_(text("pass %d: ", passes_) + (stretches.size() == 1 ? "the worst stretch " : "the worst stretches ") + where +
         text(", %.1f %% of the error energy", 100.0 * held));
  }
  const ShortPlayCount at_start = count_;
  auto in_band = [&](const Eigen::MatrixXd& x) -> Eigen::MatrixXd {
    return band_.f_low_hz > 0.0 || band_.f_high_hz > 0.0 ? signal::band_pass(x, fs, band_) : x;
  };
  const Eigen::Index edge = samples_in(o_.taper_s, fs);
  Eigen::Index reached = 0;  // the last row a short play estimated, for the log
  // One stretch, in time order: its horizons, then a short play `settle_s` past the last, so that
  // the response after it is the drive's again before the next stretch (or the whole-record step).
  auto step_through = [&](const ErrorStretch& stretch) {
    const double from_s = static_cast<double>(stretch.first) / fs, to_s = static_cast<double>(stretch.last) / fs;
    std::vector<double> horizons;
    for (double h = std::max(o_.horizon_step_s, from_s - o_.horizon_lead_s); h < to_s + o_.horizon_tail_s + 1e-9; h += o_.horizon_step_s) {
      horizons.push_back(std::min(h, desired.duration()));  // past the record's end: the whole record, once
    }
    horizons.erase(std::unique(horizons.begin(), horizons.end()), horizons.end());
    const Eigen::Index from = std::max<Eigen::Index>(0, samples_in(horizons.front() - o_.back_s, fs));
    const Eigen::Index lo = std::max<Eigen::Index>(0, from - samples_in(o_.lead_in_s, fs));
    // From the record's start the short play is the full play's beginning: no ramp of our own,
    // as the full play has none (the rig ramps in from the hold position either way).
    const Eigen::Index ramp = lo == 0 ? 0 : samples_in(o_.ramp_s, fs);
    // The response to `u` on rows [lo, end) by a short play; 0 elsewhere.
    auto play_short = [&](const signal::TimeHistory& u, Eigen::Index end) {
      const auto t0 = std::chrono::steady_clock::now();
      const ShortPlay p = short_play(rig_, u, {.first = from, .last = end, .lead_in = from - lo, .ramp = ramp});
      ++count_.plays;
      count_.seconds += p.seconds;
      count_.wall_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      Eigen::MatrixXd y = Eigen::MatrixXd::Zero(n, desired.channels());
      y.middleRows(lo, end - lo) = p.response.data();
      return y;
    };
    auto splice = [&](signal::TimeHistory& into, const Eigen::MatrixXd& y, Eigen::Index end) {
      into.data().middleRows(from, end - from) = y.middleRows(from, end - from);
      reached = std::max(reached, end);
    };
    Eigen::Index end = from;
    for (const double h : horizons) {
      end = 0;
      while (end < n && static_cast<double>(end) / fs - h <= 0) ++end;
      const Eigen::MatrixXd base = play_short(drive, end);  // the horizon grew: the current drive's answer up to it
      splice(response, base, end);
      const Eigen::VectorXd mask = stretch_mask(n, from, end, edge);
      Eigen::MatrixXd e = Eigen::MatrixXd::Zero(n, desired.channels());
      e.middleRows(from, end - from) = (desired.data() - response.data()).middleRows(from, end - from);
      const double scale = drive.data().middleRows(from, end - from).norm();
      auto to_drive = [&](const Eigen::MatrixXd& v) {
        signal::TimeHistory dv = response;
        dv.data() = v;
        return Eigen::MatrixXd(mask.asDiagonal() * inverse_(dv).data());
      };
      // J Hinv v on the counted rows, by a forward difference of short plays.
      auto tangent = [&](const Eigen::MatrixXd& v) {
        const Eigen::MatrixXd du = to_drive(v);
        const double step = o_.probe_step * scale / std::max(du.norm(), 1e-300);
        signal::TimeHistory probe = drive;
        probe.data() += step * du;
        const Eigen::MatrixXd y = play_short(probe, end);
        Eigen::MatrixXd jv = Eigen::MatrixXd::Zero(n, desired.channels());
        jv.middleRows(from, end - from) = (y - base).middleRows(from, end - from) / step;
        return jv;
      };
      const GmresSolution newton = gmres(tangent, e, o_.krylov);
      const Eigen::MatrixXd change = in_band(to_drive(newton.x));
      const double was = max_m_up_to(desired.data(), response.data(), end);
      bool kept = false;
      for (double s = 1.0; s >= 0.5 && !kept; s /= 2.0) {
        signal::TimeHistory next = drive;
        next.data() += s * change;
        signal::TimeHistory answered = response;
        splice(answered, play_short(next, end), end);
        const double now = max_m_up_to(desired.data(), answered.data(), end);
        if (log_) {
          log_(text("  horizon %.2f s: %d J v short plays, linearized residual %.3g; step %.2g: max m_i up to it %.4f -> %.4f%s", h,
                    newton.vectors, newton.relative_residual, s, was, now, now <= was ? "" : " (not kept)"));
        }
        if (now <= was) {
          drive = std::move(next);
          response = std::move(answered);
          kept = true;
        }
      }
    }
    const Eigen::Index settled = std::min(n, end + samples_in(o_.settle_s, fs));
    splice(response, play_short(drive, settled), settled);
  };
  try {
    for (const ErrorStretch& stretch : stretches) step_through(stretch);
  } catch (const DriveRefused& e) {
    if (log_) log_(std::string("  a short play was refused, the pass ends here: ") + e.what());
  }
  const double after = signal::rms_error_ratio(desired, response).maxCoeff();
  if (log_) {
    log_(text("pass %d done: max m_i %.4f -> %.4f (estimated by short plays to %.2f s); %d short plays, %.0f s of rig time%s", passes_,
              before, after, static_cast<double>(reached) / fs, count_.plays - at_start.plays, count_.seconds - at_start.seconds,
              after < before ? "" : "; no better: the whole-record step starts from the best play instead"));
  }
  // Each horizon's step is judged up to that horizon only, so the response after the last can
  // have grown more than the stretch gained: a full play of such a pass would be lost.
  if (!(after < before)) {
    drive = start_drive;
    response = start_response;
    return false;
  }
  return true;
}

}  // namespace rigdrive::control
