#pragma once
// The probes of issue 16's basin question (bench_composite_iteration): strategies that are not
// methods a rig can run, but say why the methods that are stall. The oracle steps along the
// plant's own tangent; the wrappers start any strategy elsewhere (between the known drive and its
// own first drive, or from another's) or change what it is asked near the tires' flights; the
// gated Gauss-Newton reads each tire's contact from a plant copy; continuation() iterates level
// by level.

#include "contact_map.hpp"
#include "short_play.hpp"
#include "wrapped_strategy.hpp"

#include "rigdrive/campaign/offline_rig.hpp"
#include "rigdrive/control/conjugate_gradient.hpp"
#include "rigdrive/control/gmres.hpp"
#include "rigdrive/control/forward_composite.hpp"
#include "rigdrive/control/iteration.hpp"
#include "rigdrive/signal/filter.hpp"
#include "rigdrive/signal/metrics.hpp"
#include "rigdrive/sim/plant.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <utility>
#include <vector>

namespace rigdrive::bench {

// A diagnostic, not a method a rig can run: Newton-Krylov with the plant's own Jacobian along
// the best drive, J v from a finite difference through a private copy of the plant (one offline
// play per Krylov vector), right-preconditioned by Hinv, GMRES on J Hinv y = e. If this stalls
// where the model-based Jacobians stall, no better slope will help.
//
// With a time weight w (set_time_weight; time_horizon.hpp's remedies) GMRES solves W J Hinv z = W e
// instead: over its Krylov space it minimizes the weighted residual |W (e - J Hinv z)|, and with w
// zero beyond a horizon every vector, so the correction, lives on the record up to it.
class OracleNewton : public control::Strategy {
 public:
  OracleNewton(std::unique_ptr<sim::Plant> plant, control::InverseFn inverse, int krylov, double rel_step, double scale = 1.0)
      : rig_(std::move(plant)), inverse_(std::move(inverse)), krylov_(krylov), rel_step_(rel_step), scale_(scale) {}
  std::string name() const override { return name_; }
  signal::TimeHistory first_drive(const signal::TimeHistory& desired) override { return inverse_(desired); }
  signal::TimeHistory propose(const signal::TimeHistory& desired, const signal::TimeHistory& best_drive,
                              const signal::TimeHistory& best_response) override {
    // With a short probe and a window set (a stretch stage): J v from short plays of
    // [window - back - lead, horizon) as a rig would make them, the error and the answers counted
    // from window - back on, the correction kept there (its start a 0.05 s raised cosine).
    const bool short_probe = in_stretch();
    Eigen::VectorXd counted = weight_, mask;
    Eigen::MatrixXd base;
    Eigen::Index from = 0, end = best_drive.samples(), first = 0, ramp = 0;
    const Eigen::VectorXd noise_scale = signal::rms(best_response);
    auto probe_play = [&](const signal::TimeHistory& u) { return probe_short(u, first, from, end, ramp, noise_scale); };
    if (short_probe) {
      const double fs = best_drive.sample_rate();
      stretch_rows(fs, first, from, end, ramp);
      mask = window_mask(best_drive.samples(), from, end, static_cast<Eigen::Index>(std::lround(0.05 * fs)));
      counted.head(from).setZero();
      if (!probe_->central) base = probe_play(best_drive);
    }
    Eigen::MatrixXd e = desired.data() - best_response.data();
    if (counted.size()) e = counted.asDiagonal() * e;
    auto jvp = [&](const Eigen::MatrixXd& v) {  // W J (Hinv v), v response-shaped
      signal::TimeHistory dv = best_response;
      dv.data() = v;
      Eigen::MatrixXd du = inverse_(dv).data();
      Eigen::MatrixXd jv;
      if (short_probe) {
        du = mask.asDiagonal() * du;
        const double h = probe_->rel_step * best_drive.data().middleRows(from, end - from).norm() / std::max(du.norm(), 1e-300);
        signal::TimeHistory up = best_drive, down = best_drive;
        up.data() += h * du;
        down.data() -= h * du;
        jv = probe_->central ? Eigen::MatrixXd((probe_play(up) - probe_play(down)) / (2 * h)) : Eigen::MatrixXd((probe_play(up) - base) / h);
      } else {
        const double h = rel_step_ * best_drive.data().norm() / std::max(du.norm(), 1e-300);
        signal::TimeHistory u = best_drive;
        u.data() += h * du;
        jv = (rig_.play(u).data() - best_response.data()) / h;
        ++full_plays_;
        full_seconds_ += u.duration();
      }
      if (counted.size()) jv = counted.asDiagonal() * jv;
      return jv;
    };
    // GMRES without restart (control/gmres.hpp).
    const control::GmresSolution g = control::gmres(jvp, e, krylov_);
    if (g.vectors == 0) return best_drive;  // nothing counted: nothing to correct
    const Eigen::MatrixXd& z = g.x;
    std::printf("      oracle-newton%s: %d Krylov vectors, linearized residual %.3g of |e|; probes so far: %d short plays (%.0f s), %d full "
                "plays (%.0f s)\n",
                short_probe ? " (short plays)" : "", g.vectors, g.relative_residual, short_plays_, short_seconds_, full_plays_, full_seconds_);
    signal::TimeHistory dz = best_response;
    dz.data() = z;
    Eigen::MatrixXd dd = inverse_(dz).data();
    if (short_probe) dd = mask.asDiagonal() * dd;
    signal::TimeHistory next = best_drive;
    next.data() += scale_ * dd;
    return next;
  }
  // J v from short plays in the stretch stages (set_window_from), as a rig would measure it.
  void use_short_probe(const ShortProbe& p, std::string name) {
    probe_ = p;
    name_ = std::move(name);
  }
  // Where the stage's stretch starts [s]; < 0: no stretch (the whole record, plain probes).
  void set_window_from(double s) { window_from_s_ = s; }
  bool in_stretch() const { return probe_ && window_from_s_ >= 0 && weight_.size(); }
  // The stretch stage's short play (in_stretch): from `first` (the lead-in's start, may be < 0)
  // after a ramp of `ramp` samples, the error counted on [from, end) (end: the horizon).
  void stretch_rows(double fs, Eigen::Index& first, Eigen::Index& from, Eigen::Index& end, Eigen::Index& ramp) const {
    end = weight_.size();
    while (end > 0 && weight_[end - 1] <= 0) --end;
    from = std::max<Eigen::Index>(0, static_cast<Eigen::Index>(std::lround((window_from_s_ - probe_->back_s) * fs)));
    first = from - static_cast<Eigen::Index>(std::lround(probe_->lead_s * fs));
    ramp = static_cast<Eigen::Index>(std::lround(probe_->ramp_s * fs));
  }
  const ShortProbe& probe() const { return *probe_; }
  // The probes' short plays so far and their rig seconds (ramp-in included).
  control::ShortPlayCount short_plays() const override { return {short_plays_, short_seconds_}; }
  // Per sample, on the error and on J's answers; empty: none (the plain oracle).
  void set_time_weight(Eigen::VectorXd w) { weight_ = std::move(w); }

 protected:
  // One counted probe: the short play of rows [first, end), the stretch from `from` (short_play), with the probe's noise;
  // samples x responses, 0 outside [max(0, first), end).
  Eigen::MatrixXd probe_short(const signal::TimeHistory& u, Eigen::Index first, Eigen::Index from, Eigen::Index end, Eigen::Index ramp,
                              const Eigen::VectorXd& noise_scale) {
    Eigen::MatrixXd y = Eigen::MatrixXd::Zero(u.samples(), noise_scale.size());
    y.middleRows(std::max<Eigen::Index>(0, first), end - std::max<Eigen::Index>(0, first)) = short_play(rig_, u, first, from, end, ramp, &short_seconds_);
    add_probe_noise(y, noise_scale, probe_->noise, rng_);
    ++short_plays_;
    return y;
  }
  campaign::OfflineRig& plant_rig() { return rig_; }  // the private plant copy (diagnostics; short plays)
  const Eigen::VectorXd& time_weight() const { return weight_; }
  double window_from() const { return window_from_s_; }

 private:
  campaign::OfflineRig rig_;
  control::InverseFn inverse_;
  int krylov_;
  double rel_step_;
  double scale_;  // < 1: a share of the Newton step, to follow the descent path rather than jump
  Eigen::VectorXd weight_;
  std::string name_ = "oracle-newton";
  std::optional<ShortProbe> probe_;
  double window_from_s_ = -1;
  std::mt19937 rng_{16};
  int short_plays_ = 0, full_plays_ = 0;
  double short_seconds_ = 0, full_seconds_ = 0;
};

// oracle-rig with probe_whole=gn-secant or fwls: the short-probe oracle in @event's stretch stages, another
// strategy on the whole record, so that no full play is spent on probing the tangent. Both see
// every play (the secants are the plays').
class StretchOracle : public control::Strategy {
 public:
  StretchOracle(std::unique_ptr<OracleNewton> oracle, std::unique_ptr<control::Strategy> whole)
      : oracle_(std::move(oracle)), whole_(std::move(whole)) {}
  std::string name() const override { return oracle_->name() + "+" + whole_->name(); }
  signal::TimeHistory first_drive(const signal::TimeHistory& desired) override {
    oracle_->first_drive(desired);
    return whole_->first_drive(desired);
  }
  void observe(const signal::TimeHistory& drive, const signal::TimeHistory& response) override {
    oracle_->observe(drive, response);
    whole_->observe(drive, response);
  }
  signal::TimeHistory propose(const signal::TimeHistory& desired, const signal::TimeHistory& best_drive,
                              const signal::TimeHistory& best_response) override {
    return oracle_->in_stretch() ? oracle_->propose(desired, best_drive, best_response) : whole_->propose(desired, best_drive, best_response);
  }
  OracleNewton& oracle() { return *oracle_; }

 private:
  std::unique_ptr<OracleNewton> oracle_;
  std::unique_ptr<control::Strategy> whole_;
};

// Any strategy, started from the known drive moved a share `alpha` of the way towards the
// strategy's own first drive (0: the known drive, 1: the strategy's): where each start converges
// tells a basin (a local minimum between the two) from a slow descent.
class StartBetween : public WrappedStrategy {
 public:
  // `band`: when set, only that band of the difference is kept (the rest of the first drive is
  // the known one): which band of the first drive puts it in the wrong basin.
  StartBetween(std::shared_ptr<control::Strategy> inner, signal::TimeHistory known, double alpha,
               std::optional<signal::BandPass> band = std::nullopt)
      : WrappedStrategy(std::move(inner)), known_(std::move(known)), alpha_(alpha), band_(band) {}
  signal::TimeHistory first_drive(const signal::TimeHistory& desired) override {
    signal::TimeHistory d = WrappedStrategy::first_drive(desired);
    Eigen::MatrixXd diff = d.data() - known_.data();
    if (band_) diff = signal::band_pass(diff, d.sample_rate(), *band_);
    d.data() = known_.data() + alpha_ * diff;
    return d;
  }

 private:
  signal::TimeHistory known_;
  double alpha_;
  std::optional<signal::BandPass> band_;
};

// Any strategy's first drive wrong only inside the time window [from_s, to_s] (the rest the known
// drive), or with `outside` only outside it, the mask's edges raised-cosine ramps of `ramp_s`:
// whether one event's stretch of the first drive is enough to put the iteration in the basin.
class StartInWindow : public WrappedStrategy {
 public:
  StartInWindow(std::shared_ptr<control::Strategy> inner, signal::TimeHistory known, double from_s, double to_s, bool outside,
                double ramp_s = 0.1)
      : WrappedStrategy(std::move(inner)), known_(std::move(known)), mask_(known_.samples()) {
    const double fs = known_.sample_rate();
    for (Eigen::Index t = 0; t < mask_.size(); ++t) {
      const double s = static_cast<double>(t) / fs;
      const double in = std::min(s - from_s, to_s - s);  // > 0 inside, its distance to the nearer edge
      const double m = in >= ramp_s ? 1.0 : in <= 0 ? 0.0 : 0.5 * (1.0 - std::cos(M_PI * in / ramp_s));
      mask_[t] = outside ? 1.0 - m : m;
    }
  }
  signal::TimeHistory first_drive(const signal::TimeHistory& desired) override {
    signal::TimeHistory d = WrappedStrategy::first_drive(desired);
    d.data() = known_.data() + mask_.asDiagonal() * (d.data() - known_.data());
    return d;
  }

 private:
  signal::TimeHistory known_;
  Eigen::VectorXd mask_;
};

// A floor under the pads where their tires fly: measured, the trailer's basin is one stretch
// where the steps have pulled the right pad 100-160 mm below the first drive while its tire is in
// the air, where the target's is on its pad. In flight the pad has no gain, so no tangent pulls
// it back up. Here every proposal's pad is kept at or above the first drive minus `margin` in
// the samples where that pad's tire is off under the best drive (a rig would read that from its
// load cells; here from a private copy of the plant), so that the tire lands again and the pad
// regains its gain. The target's own flights need the pads somewhat below the first drive, hence
// the margin.
class FlightFloor : public WrappedStrategy {
 public:
  FlightFloor(std::shared_ptr<control::Strategy> inner, std::unique_ptr<sim::Plant> plant, double margin)
      : WrappedStrategy(std::move(inner)), plant_(std::move(plant)), margin_(margin) {}
  signal::TimeHistory first_drive(const signal::TimeHistory& desired) override {
    first_ = WrappedStrategy::first_drive(desired);
    return first_;
  }
  signal::TimeHistory propose(const signal::TimeHistory& desired, const signal::TimeHistory& best_drive,
                              const signal::TimeHistory& best_response) override {
    signal::TimeHistory next = WrappedStrategy::propose(desired, best_drive, best_response);
    const Eigen::MatrixXd off = flight_map(*plant_, best_drive, 0);
    long raised = 0;
    for (Eigen::Index ch = 0; ch < next.channels(); ++ch) {
      for (Eigen::Index t = 0; t < next.samples(); ++t) {
        const double floor = first_(t, ch) - margin_;
        if (off(t, ch) > 0 && next(t, ch) < floor) {
          next(t, ch) = floor;
          ++raised;
        }
      }
    }
    std::printf("      flight floor: %ld samples raised to the first drive - %.0f mm\n", raised, 1e3 * margin_);
    return next;
  }

 private:
  std::unique_ptr<sim::Plant> plant_;
  double margin_;
  signal::TimeHistory first_;
};

// Flight clearance, with the known drive's flight map (a diagnostic upper bound: a rig does not
// know where the target's tires fly): the first drive's pads pulled down by `depth` where the
// target's tire is off its pad, so that the pad does not hold the tire up where it should fly;
// with `hold`, every later correction is kept out of those flights too (there the tangent is
// zero, and a linear model's correction pushes the pad back into the tire).
class FlightClearance : public WrappedStrategy {
 public:
  FlightClearance(std::shared_ptr<control::Strategy> inner, Eigen::MatrixXd map, double depth, bool hold)
      : WrappedStrategy(std::move(inner)), map_(std::move(map)), depth_(depth), hold_(hold) {}
  signal::TimeHistory first_drive(const signal::TimeHistory& desired) override {
    signal::TimeHistory d = WrappedStrategy::first_drive(desired);
    d.data() -= depth_ * map_;
    return d;
  }
  signal::TimeHistory propose(const signal::TimeHistory& desired, const signal::TimeHistory& best_drive,
                              const signal::TimeHistory& best_response) override {
    signal::TimeHistory next = WrappedStrategy::propose(desired, best_drive, best_response);
    if (hold_) next.data() = best_drive.data() + (next.data() - best_drive.data()).cwiseProduct((1.0 - map_.array()).matrix());
    return next;
  }

 private:
  Eigen::MatrixXd map_;
  double depth_;
  bool hold_;
};

// Contact-aware weights, with the known drive's flight map (a diagnostic): for the first
// `iterations` proposals the strategy is asked to correct only w o e, w = 1 - (1 - floor) x (a
// tire is off in the target near this sample), so that the steps fix the smooth stretches first
// and leave the events' error, which the tangent cannot reduce, for later.
class EventWeights : public WrappedStrategy {
 public:
  EventWeights(std::shared_ptr<control::Strategy> inner, Eigen::VectorXd near_event, double floor, int iterations)
      : WrappedStrategy(std::move(inner)), weight_(1.0 - (1.0 - floor) * near_event.array()), iterations_(iterations) {}
  signal::TimeHistory propose(const signal::TimeHistory& desired, const signal::TimeHistory& best_drive,
                              const signal::TimeHistory& best_response) override {
    if (proposals_++ >= iterations_) return WrappedStrategy::propose(desired, best_drive, best_response);
    signal::TimeHistory weighted = best_response;
    weighted.data() += weight_.asDiagonal() * (desired.data() - best_response.data());
    return WrappedStrategy::propose(weighted, best_drive, best_response);
  }

 private:
  Eigen::VectorXd weight_;
  int iterations_;
  int proposals_ = 0;
};

// Gauss-Newton through H gated by the tires' contact along the best drive: J du = H (c o du),
// c(t) = 0 where that actuator's tire is off its pad, 1 elsewhere, so that the model gives the
// pad no gain where it has none. A rig would read c from its actuators' load cells; here it is
// read from a private copy of the plant (a diagnostic). Levenberg-Marquardt on the measured error
// as gn-linear (damping lambda s, conjugate gradients on the normal equations).
class GatedGaussNewton : public control::Strategy {
 public:
  GatedGaussNewton(const sysid::InverseFir& forward, control::InverseFn first, std::unique_ptr<sim::Plant> plant, double lambda, int cg)
      : forward_(forward), first_(std::move(first)), plant_(std::move(plant)), lambda_(lambda), cg_(cg) {}
  std::string name() const override { return "gauss-newton-gated"; }
  signal::TimeHistory first_drive(const signal::TimeHistory& desired) override {
    weights_ = signal::rms(desired).cwiseInverse();
    return first_(desired);
  }
  signal::TimeHistory propose(const signal::TimeHistory& desired, const signal::TimeHistory& best_drive,
                              const signal::TimeHistory& best_response) override {
    const Eigen::MatrixXd contact = (1.0 - flight_map(*plant_, best_drive, 0).array()).matrix();
    const control::ForwardJacobian J(forward_, best_drive.data(), nullptr);
    double s = 0.0;
    for (int i = 0; i < forward_.taps(); ++i) s += (weights_.asDiagonal() * forward_.tap(i)).squaredNorm();
    const double mu = lambda_ * s / static_cast<double>(best_drive.channels());
    const Eigen::VectorXd w2 = weights_.array().square();
    auto normal = [&](const Eigen::MatrixXd& x) -> Eigen::MatrixXd {
      const Eigen::MatrixXd y = J.apply(x.cwiseProduct(contact)) * w2.asDiagonal();
      return Eigen::MatrixXd(J.apply_transpose(y).cwiseProduct(contact) + mu * x);
    };
    const Eigen::MatrixXd e = desired.data() - best_response.data();
    const Eigen::MatrixXd b = J.apply_transpose(Eigen::MatrixXd(e * w2.asDiagonal())).cwiseProduct(contact);
    const Eigen::MatrixXd x = control::conjugate_gradient(normal, b, cg_, 1e-4).x;
    signal::TimeHistory out = best_drive;
    out.data() += x;
    return out;
  }

 private:
  const sysid::InverseFir& forward_;
  control::InverseFn first_;
  std::unique_ptr<sim::Plant> plant_;
  double lambda_;
  int cg_;
  Eigen::VectorXd weights_;
};

// Any strategy's iterations, started from another strategy's first drive (bench first_from=).
class FirstFrom : public WrappedStrategy {
 public:
  FirstFrom(std::shared_ptr<control::Strategy> inner, std::shared_ptr<control::Strategy> donor)
      : WrappedStrategy(std::move(inner)), donor_(std::move(donor)) {}
  signal::TimeHistory first_drive(const signal::TimeHistory& desired) override {
    WrappedStrategy::first_drive(desired);  // the strategy's own set-up (e.g. its weights)
    return donor_->first_drive(desired);
  }

 private:
  std::shared_ptr<control::Strategy> donor_;
};

// Continuation in level: iterate on the target scaled to levels[0] (e.g. 0.6, where the tires fly
// less), then carry the best drive, scaled, and the strategy with what it learnt to the
// next level, up to 1. plays[k] plays at level k (the first drive of each level is one of them);
// the last level gets what is left of the budget, 1 + options.max_iterations plays in all. Every
// play's m_i is against the full target, the best of them is the result.
using LevelProgress = std::function<void(const control::IterationStep&, double level, double stage_max_m)>;
inline control::IterationResult continuation(control::Rig& rig, const std::shared_ptr<control::Strategy>& first,
                                      const std::shared_ptr<control::Strategy>& inner, const signal::TimeHistory& target,
                                      const control::IterationOptions& options, const std::vector<std::string>& levels,
                                      const std::vector<std::string>& plays, const LevelProgress& progress) {
  if (plays.size() + 1 != levels.size()) {
    std::fprintf(stderr, "bench_composite_iteration: levels=%zu values need level_plays= one fewer (plays at every level but the last)\n",
                 levels.size());
    std::exit(2);
  }
  control::IterationResult out;
  out.strategy = inner->name();
  int budget = 1 + options.max_iterations;
  std::optional<signal::TimeHistory> carried;
  double previous_level = 0;
  for (std::size_t k = 0; k < levels.size() && budget > 0; ++k) {
    const double level = std::atof(levels[k].c_str());
    if (!(level > 0 && level <= 1)) {
      std::fprintf(stderr, "bench_composite_iteration: level %s is not in (0, 1]\n", levels[k].c_str());
      std::exit(2);
    }
    const int n = k + 1 < levels.size() ? std::min(budget, std::atoi(plays[k].c_str())) : budget;
    if (n < 1) {
      std::fprintf(stderr, "bench_composite_iteration: level_plays needs at least 1 play per level\n");
      std::exit(2);
    }
    budget -= n;
    signal::TimeHistory scaled = target;
    scaled.data() *= level;
    std::shared_ptr<control::Strategy> s = first;
    if (carried) {
      carried->data() *= level / previous_level;
      s = std::make_shared<StartBetween>(inner, *carried, 0.0);
    }
    control::IterationOptions o = options;
    o.max_iterations = n - 1;
    o.tau = k + 1 < levels.size() ? 1e-9 : options.tau;  // below the top level: use every play
    const control::IterationResult stage = control::iterate(rig, *s, scaled, o);
    for (const auto& st : stage.steps) {
      control::IterationStep full = st;
      full.iteration = static_cast<int>(out.steps.size());
      full.error_ratio = signal::rms_error_ratio(target, st.response);
      out.steps.push_back(full);
      if (full.max_error_ratio() < out.steps[out.best].max_error_ratio()) out.best = out.steps.size() - 1;
      if (progress) progress(out.steps.back(), level, st.max_error_ratio());
    }
    carried = stage.best_step().drive;
    previous_level = level;
    budget += n - static_cast<int>(stage.steps.size());  // a level that stopped early (step too small) leaves its plays to the next
  }
  out.converged = (out.best_step().error_ratio.array() <= options.tau).all();
  return out;
}

}  // namespace rigdrive::bench
