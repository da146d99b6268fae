#include "rigdrive/control/iteration.hpp"

#include "rigdrive/signal/damage.hpp"
#include "rigdrive/signal/metrics.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <functional>
#include <optional>
#include <stdexcept>

namespace rigdrive::control {

namespace {

bool band_limited(const signal::BandPass& b) { return b.f_low_hz > 0.0 || b.f_high_hz > 0.0; }

Eigen::MatrixXd limit_band(const Eigen::MatrixXd& x, double fs, const signal::BandPass& band) {
  return band_limited(band) ? signal::band_pass(x, fs, band) : x;
}

void check_shape(const signal::TimeHistory& th, Eigen::Index channels, Eigen::Index samples, double fs, const char* what) {
  if (th.channels() != channels || th.samples() != samples || th.sample_rate() != fs) {
    throw std::runtime_error(std::string(what) + " has " + std::to_string(th.channels()) + " channels x " +
                             std::to_string(th.samples()) + " samples at " + std::to_string(th.sample_rate()) +
                             " Hz; expected " + std::to_string(channels) + " x " + std::to_string(samples) + " at " +
                             std::to_string(fs) + " Hz");
  }
}

// Converged: every m_i <= tau, and every damage ratio in the band when one is asked for.
bool done(const IterationStep& s, const IterationOptions& opt) {
  if (!(s.error_ratio.array() <= opt.tau).all()) return false;
  return !opt.damage_band ||
         (s.damage_ratio.array() >= opt.damage_band->first && s.damage_ratio.array() <= opt.damage_band->second).all();
}

// A refusal that ends the iteration at the best drive so far (IterationOptions::stop_when_refused).
void stop_at_best(IterationResult& result, const DriveRefused& e) {
  result.refusal = e.what();
  result.stop_reason = std::string("stopped at the best drive so far (iteration ") + std::to_string(result.best_step().iteration) +
                       "): " + e.what();
}

std::string finish(IterationResult& result, const IterationOptions& opt) {
  result.converged = done(result.best_step(), opt);
  if (result.converged) {
    std::string why = "every m_i <= " + std::to_string(opt.tau);
    if (opt.damage_band) {
      why += " and every damage ratio (b = " + std::to_string(opt.damage_exponent) + ") in [" +
             std::to_string(opt.damage_band->first) + ", " + std::to_string(opt.damage_band->second) + "]";
    }
    return why;
  }
  if (!result.stop_reason.empty()) return result.stop_reason;
  return "reached " + std::to_string(opt.max_iterations) + " iterations";
}

// The loop with per-cell gains (iteration.hpp). `next` makes and plays the drive that corrects
// the best one towards the target.
using PlayNext = std::function<IterationStep(const signal::TimeHistory& target, const IterationStep& best, int i, double step)>;

void iterate_with_gains(IterationResult& result, const signal::TimeHistory& desired, const IterationOptions& opt,
                        const PlayNext& next, const IterationProgress& progress) {
  IterationGain gain(*opt.gain, desired.samples(), desired.channels(), desired.sample_rate());
  auto error_of = [&](const IterationStep& s) { return Eigen::MatrixXd(desired.data() - s.response.data()); };
  Eigen::MatrixXd best_cells = gain.cell_rms(error_of(result.best_step()));
  for (int i = 1; i <= opt.max_iterations; ++i) {
    if (done(result.best_step(), opt)) break;
    const IterationStep& best = result.best_step();
    signal::TimeHistory target = best.response;
    target.data() += gain.gained(error_of(best));
    std::optional<IterationStep> played;
    try {
      played = next(target, best, i, gain.gains().maxCoeff());
    } catch (const DriveRefused& e) {
      if (!opt.stop_when_refused) throw;
      stop_at_best(result, e);
      break;
    }
    IterationStep s = std::move(*played);
    const Eigen::MatrixXd cells = gain.cell_rms(error_of(s));
    const double before = result.best_step().max_error_ratio();
    if (s.max_error_ratio() > before) {
      s.accepted = false;
      char note[160];
      std::snprintf(note, sizeof note, "max m_i grew %.4g -> %.4g: kept the previous drive, every cell's gain halved", before,
                    s.max_error_ratio());
      s.note = note;
    }
    gain.update(best_cells, cells, s.accepted);
    result.steps.push_back(std::move(s));
    if (result.steps.back().accepted) {
      result.best = result.steps.size() - 1;
      best_cells = cells;
    }
    if (progress) progress(result.steps.back());
    if (gain.exhausted()) {
      result.stop_reason = "diverging: every cell's gain fell below " + std::to_string(opt.gain->min);
      break;
    }
  }
  result.stop_reason = finish(result, opt);
}

}  // namespace

LinearIteration::LinearIteration(InverseFn inverse, Eigen::VectorXd weights, std::string label)
    : inverse_(std::move(inverse)), weights_(std::move(weights)), label_(std::move(label)) {}

signal::TimeHistory LinearIteration::first_drive(const signal::TimeHistory& desired) { return inverse_(desired); }

signal::TimeHistory LinearIteration::propose(const signal::TimeHistory& desired, const signal::TimeHistory& best_drive,
                                             const signal::TimeHistory& best_response) {
  signal::TimeHistory error = desired;
  error.data() -= best_response.data();
  signal::TimeHistory next = best_drive;
  const signal::TimeHistory correction = inverse_(error);
  if (weights_.size() == 0) {
    next.data() += correction.data();
  } else {
    if (weights_.size() != next.channels()) throw std::invalid_argument("linear iteration: one weight per drive channel");
    next.data() += correction.data() * weights_.asDiagonal();
  }
  return next;
}

IterationResult iterate(Rig& rig, Strategy& strategy, const signal::TimeHistory& desired, const IterationOptions& opt,
                        const IterationProgress& progress) {
  if (desired.channels() != rig.response_channels()) {
    throw std::invalid_argument("iteration: the desired response has " + std::to_string(desired.channels()) +
                                " channels, the rig records " + std::to_string(rig.response_channels()));
  }
  if (desired.sample_rate() != rig.sample_rate()) {
    throw std::invalid_argument("iteration: the desired response is at " + std::to_string(desired.sample_rate()) +
                                " Hz, the rig runs at " + std::to_string(rig.sample_rate()) + " Hz: resample it first");
  }
  if (!(opt.tau > 0.0) || opt.max_iterations < 0 || !(opt.min_step > 0.0 && opt.min_step <= 1.0)) {
    throw std::invalid_argument("iteration: need tau > 0, max_iterations >= 0 and 0 < min_step <= 1");
  }
  if (opt.damage_band && !(opt.damage_band->first > 0.0 && opt.damage_band->second >= opt.damage_band->first)) {
    throw std::invalid_argument("iteration: the damage band needs 0 < low <= high");
  }
  const double fs = rig.sample_rate();
  IterationResult result;
  result.strategy = strategy.name();
  // The strategy's computation between two plays: observe() of the last play and the next propose().
  using clock = std::chrono::steady_clock;
  double observed_seconds = 0.0;
  auto since = [](clock::time_point t) { return std::chrono::duration<double>(clock::now() - t).count(); };
  ShortPlayCount shorts_before;  // the strategy's short plays up to the last play

  auto play = [&](signal::TimeHistory drive, int iteration, double step, double computing) {
    check_shape(drive, rig.drive_channels(), desired.samples(), fs, "the drive");
    const std::string which = "iteration " + std::to_string(iteration) + ": ";
    IterationStep s;
    s.iteration = iteration;
    s.step = step;
    try {
      if (opt.limit_drive) {
        drive = opt.limit_drive(drive);
        check_shape(drive, rig.drive_channels(), desired.samples(), fs, "the limited drive");
      }
      if (opt.check_drive) {
        if (auto why = opt.check_drive(drive)) throw DriveRefused(*why);
      }
      s.response = rig.play(drive);
    } catch (const DriveRefused& e) {
      throw DriveRefused(which + e.what());  // the same refusal, saying which drive it was
    }
    check_shape(s.response, desired.channels(), desired.samples(), fs, "the rig's response");
    s.drive = std::move(drive);
    s.error_ratio = signal::rms_error_ratio(desired, s.response);
    s.damage_ratio = signal::damage_ratio(desired.data(), s.response.data(), {opt.damage_exponent}).row(0).transpose();
    s.damage_exponent = opt.damage_exponent;
    const ShortPlayCount shorts = strategy.short_plays();
    s.short_plays = {shorts.plays - shorts_before.plays, shorts.seconds - shorts_before.seconds,
                     shorts.wall_seconds - shorts_before.wall_seconds};
    shorts_before = shorts;
    s.seconds_computing = std::max(0.0, computing - s.short_plays.wall_seconds);
    const auto t = clock::now();
    strategy.observe(s.drive, s.response);
    observed_seconds = since(t);
    return s;
  };

  const auto t0 = clock::now();
  signal::TimeHistory c0 = strategy.first_drive(desired);
  c0.data() = limit_band(c0.data(), fs, opt.correction_band);
  result.steps.push_back(play(std::move(c0), 0, 1.0, since(t0)));
  if (progress) progress(result.steps.back());

  if (opt.gain) {
    iterate_with_gains(result, desired, opt, [&](const signal::TimeHistory& target, const IterationStep& base, int i, double step) {
      const auto t = clock::now();
      const signal::TimeHistory candidate = strategy.propose(target, base.drive, base.response);
      check_shape(candidate, rig.drive_channels(), desired.samples(), fs, "the proposed drive");
      signal::TimeHistory drive = base.drive;
      drive.data() += limit_band(candidate.data() - base.drive.data(), fs, opt.correction_band);
      return play(std::move(drive), i, step, observed_seconds + since(t));
    }, progress);
    return result;
  }

  double step = 1.0;
  for (int i = 1; i <= opt.max_iterations; ++i) {
    const IterationStep& best = result.steps[result.best];
    if (done(best, opt)) break;
    const auto t = clock::now();
    const signal::TimeHistory candidate = strategy.propose(desired, best.drive, best.response);
    check_shape(candidate, rig.drive_channels(), desired.samples(), fs, "the proposed drive");
    signal::TimeHistory drive = best.drive;
    drive.data() += step * limit_band(candidate.data() - best.drive.data(), fs, opt.correction_band);
    std::optional<IterationStep> played;
    try {
      played = play(std::move(drive), i, step, observed_seconds + since(t));
    } catch (const DriveRefused& e) {
      if (!opt.stop_when_refused) throw;
      stop_at_best(result, e);
      break;
    }
    IterationStep s = std::move(*played);
    const double before = result.steps[result.best].max_error_ratio();
    if (s.max_error_ratio() > before) {
      s.accepted = false;
      char note[160];
      if (strategy.sizes_its_own_steps()) {
        std::snprintf(note, sizeof note, "max m_i grew %.4g -> %.4g: kept the previous drive (the strategy sizes its own steps)", before,
                      s.max_error_ratio());
      } else {
        std::snprintf(note, sizeof note, "max m_i grew %.4g -> %.4g: kept the previous drive, step %.3g -> %.3g", before,
                      s.max_error_ratio(), step, step / 2.0);
        step /= 2.0;
      }
      s.note = note;
    }
    result.steps.push_back(std::move(s));
    if (result.steps.back().accepted) result.best = result.steps.size() - 1;
    if (progress) progress(result.steps.back());
    if (step < opt.min_step) {
      result.stop_reason = "diverging: step fell below " + std::to_string(opt.min_step);
      break;
    }
  }
  result.stop_reason = finish(result, opt);
  return result;
}

}  // namespace rigdrive::control
