#pragma once
// A forward model with the tires' liftoff in it, identified from the noise run only (as a rig
// could), and a first drive solved through it (bench_composite_iteration first_from=lift).
// Issue 16: from the inverse FIR's first drive, which assumes every tire on its pad throughout,
// every strategy stalls in a basin near 0.105; from a start near the known drive they converge.
//
// The model, per tire a (drive channel a under response channel a, its spindle):
//   c_a  = HP u_a - II((H u)_a)           the tire's compression change as H sees it (pad minus
//                                         spindle above 0.5 Hz; II a double integral)
//   l_a  = max(0, -c_a - delta)           how far the pad is below where the tire leaves it
//   y    = H_u u + H_l l                  one FIR from [u, l] to the responses
// The pad pulls on the tire where the linear model is right only while it touches; l is that
// missing pull, so H_l learns what the force lost in a flight does to the responses. delta
// (the static deflection) is chosen on the noise run's held-out part, H_u and H_l by least
// squares with it. The drive is found by Levenberg-Marquardt steps on the model (nonlinear in u
// through l's switch), from Hinv * target.
// from_response (bench lift_spindle=target): the spindle's motion in c taken from the record
// instead of from H: the noise run's measured one to fit, the target's own to solve the drive.
// In a flight the spindle does not move as H says; at the right drive it moves as the target.

#include "wrapped_strategy.hpp"

#include "rigdrive/limits/forward_model.hpp"
#include "rigdrive/control/conjugate_gradient.hpp"
#include "rigdrive/control/forward_composite.hpp"
#include "rigdrive/control/iteration.hpp"
#include "rigdrive/signal/fft.hpp"
#include "rigdrive/signal/filter.hpp"
#include "rigdrive/signal/metrics.hpp"

#include <Eigen/Dense>

#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace rigdrive::bench {

// Each column in the frequency domain, faded in over f_low..2 f_low and zero below
// (accelerations say nothing near 0 Hz, and there the spindle follows the pad); `integrate`:
// doubly integrated too, -X(f) / (2 pi f)^2. Zero-padded to twice the length: the operator is
// symmetric, so it is its own transpose.
inline Eigen::MatrixXd high_passed(const Eigen::MatrixXd& x, double fs, double f_low, bool integrate) {
  const Eigen::Index L = x.rows();
  const Eigen::Index nfft = signal::fast_fft_size(2 * L);
  Eigen::MatrixXd out(L, x.cols());
  for (Eigen::Index ch = 0; ch < x.cols(); ++ch) {
    Eigen::VectorXcd X = signal::rfft(x.col(ch), nfft);
    for (Eigen::Index k = 0; k < X.size(); ++k) {
      const double f = static_cast<double>(k) * fs / static_cast<double>(nfft);
      const double w = f < f_low ? 0.0 : f < 2 * f_low ? 0.5 * (1.0 - std::cos(M_PI * (f - f_low) / f_low)) : 1.0;
      X[k] *= w == 0.0 ? 0.0 : integrate ? -w / std::pow(2 * M_PI * f, 2) : w;
    }
    out.col(ch) = signal::irfft(X, nfft).head(L);
  }
  return out;
}

class LiftModel {
 public:
  // H (drive to response, from the noise run) gives the compression; the augmented FIR is fitted
  // for each delta and the one with the least held-out error (mean over the responses) kept.
  LiftModel(const signal::TimeHistory& noise, const signal::TimeHistory& response, limits::ForwardModel h,
            limits::ForwardOptions options, const std::vector<double>& deltas, bool from_response = false, double servo_hz = 0)
      : h_(std::move(h)), fs_(noise.sample_rate()), n_(noise.channels()), from_response_(from_response), servo_hz_(servo_hz) {
    if (response.channels() < n_) throw std::invalid_argument("lift model: needs a response (spindle) per drive channel");
    options.holdout_fraction = 0.2;
    std::printf("  lift model: H alone, held-out error ratio %.4f\n", limits::identify_forward_fir(noise, response, options).fit.holdout_error_ratio.mean());
    double best = INFINITY;
    const Eigen::MatrixXd measured = spindle(response.data());
    for (double d : deltas) {
      delta_ = d;
      const Eigen::MatrixXd l = lift(noise.data(), from_response ? &measured : nullptr);
      std::vector<signal::ChannelInfo> info = noise.channel_infos();
      for (Eigen::Index a = 0; a < n_; ++a) info.push_back({.name = "lift" + std::to_string(a + 1), .unit = "m"});
      const signal::TimeHistory in(info, fs_, augmented(noise.data(), l));
      std::optional<limits::ForwardIdentification> id;
      try {
        id = limits::identify_forward_fir(in, response, options);
      } catch (const std::invalid_argument& e) {  // e.g. a tire that never lifts at this delta
        std::printf("  lift model: delta %5.1f mm skipped: %s\n", 1e3 * d, e.what());
        continue;
      }
      const double err = id->fit.holdout_error_ratio.mean();
      long lifted = 0;
      for (Eigen::Index t = 0; t < l.rows(); ++t) lifted += l.row(t).maxCoeff() > 0 ? 1 : 0;
      std::printf("  lift model: delta %5.1f mm, the noise run lifted in %5.2f %% of its samples, held-out error ratio %.4f\n", 1e3 * d,
                  100.0 * static_cast<double>(lifted) / static_cast<double>(l.rows()), err);
      if (err < best) {
        best = err;
        best_delta_ = d;
        aug_ = std::make_unique<limits::ForwardModel>(std::move(id->model));
      }
    }
    if (!aug_) throw std::invalid_argument("lift model: no delta in lift_deltas gave a model");
    delta_ = best_delta_;
  }

  double delta() const { return delta_; }
  // The pads' position from their setpoints: the servo loop's first-order lag at `servo_hz`
  // (a rig's position loop bandwidth; 0: the setpoint itself), one sample late as the responses
  // are; `transpose`: the same filter's adjoint (run backwards in time).
  Eigen::MatrixXd pad(const Eigen::MatrixXd& u, bool transpose = false) const {
    if (servo_hz_ <= 0) return u;
    const double a = std::exp(-2 * M_PI * servo_hz_ / fs_);
    Eigen::MatrixXd x = Eigen::MatrixXd::Zero(u.rows(), u.cols());
    const Eigen::Index L = u.rows();
    if (!transpose) {  // x_t = a x_{t-1} + (1 - a) u_{t-1}
      for (Eigen::Index t = 1; t < L; ++t) x.row(t) = a * x.row(t - 1) + (1 - a) * u.row(t - 1);
    } else {  // w_t = sum_{s > t} (1 - a) a^(s - t - 1) v_s
      Eigen::RowVectorXd acc = Eigen::RowVectorXd::Zero(u.cols());
      for (Eigen::Index t = L - 2; t >= 0; --t) {
        acc = a * acc + u.row(t + 1);
        x.row(t) = (1 - a) * acc;
      }
    }
    return x;
  }
  bool from_response() const { return from_response_; }
  // The spindles' displacement above 0.5 Hz from their accelerations (the first n responses).
  Eigen::MatrixXd spindle(const Eigen::MatrixXd& y) const { return high_passed(Eigen::MatrixXd(y.leftCols(n_)), fs_, 0.5, true); }
  // The compression with the spindle's motion `z` given (from a record), or as H predicts it.
  Eigen::MatrixXd compression(const Eigen::MatrixXd& u, const Eigen::MatrixXd* z = nullptr) const {
    return high_passed(pad(u), fs_, 0.5, false) - (z ? *z : spindle(h_.apply(u)));
  }
  Eigen::MatrixXd lift(const Eigen::MatrixXd& u, const Eigen::MatrixXd* z = nullptr) const {
    return (-compression(u, z).array() - delta_).cwiseMax(0.0).matrix();
  }
  Eigen::MatrixXd predict(const Eigen::MatrixXd& u, const Eigen::MatrixXd* z = nullptr) const {
    return aug_->apply(augmented(u, lift(u, z)));
  }
  // The response H alone predicts, for comparison.
  Eigen::MatrixXd predict_linear(const Eigen::MatrixXd& u) const { return h_.apply(u); }

  // J du along u: H_u du + H_l (s o -C du), s = 1 where the pad is below the liftoff point.
  // C du = HP du - II(H du), its transpose C^T w = HP w - H^T II(w).
  struct Tangent {
    const LiftModel& m;
    Eigen::MatrixXd switched;  // samples x n, 1 where l > 0
    control::ForwardJacobian aug, h;
    bool fixed_spindle;  // z given: C du = HP du
    Tangent(const LiftModel& model, const Eigen::MatrixXd& u, const Eigen::MatrixXd* z)
        : m(model), switched((model.lift(u, z).array() > 0).cast<double>().matrix()),
          aug(model.aug_->fir(), Eigen::MatrixXd::Zero(u.rows(), 2 * model.n_), nullptr), h(model.h_.fir(), u, nullptr),
          fixed_spindle(z != nullptr) {}
    Eigen::MatrixXd apply(const Eigen::MatrixXd& du) const {
      Eigen::MatrixXd c = high_passed(m.pad(du), m.fs_, 0.5, false);
      if (!fixed_spindle) c -= high_passed(Eigen::MatrixXd(h.apply(du).leftCols(m.n_)), m.fs_, 0.5, true);
      return aug.apply(augmented(du, Eigen::MatrixXd(-c.cwiseProduct(switched))));
    }
    Eigen::MatrixXd apply_transpose(const Eigen::MatrixXd& w) const {
      const Eigen::MatrixXd g = aug.apply_transpose(w);  // samples x 2n
      const Eigen::MatrixXd gl = -g.rightCols(m.n_).cwiseProduct(switched);
      Eigen::MatrixXd out = g.leftCols(m.n_) + m.pad(high_passed(gl, m.fs_, 0.5, false), true);
      if (fixed_spindle) return out;
      Eigen::MatrixXd spindle = Eigen::MatrixXd::Zero(w.rows(), w.cols());
      spindle.leftCols(m.n_) = high_passed(gl, m.fs_, 0.5, true);
      return Eigen::MatrixXd(out - h.apply_transpose(spindle));
    }
  };

  // Levenberg-Marquardt on the model alone: u minimizing ||W (desired - model(u))||^2, W the
  // responses' inverse RMS, `steps` steps from u0, each solved by conjugate gradients; the
  // damping shrinks after a step that lowered the model's cost and grows after one that did not.
  // Every step is band-passed to `band`, as the iteration's corrections are.
  Eigen::MatrixXd solve(const Eigen::MatrixXd& desired, Eigen::MatrixXd u, int steps, int cg, double lambda,
                        const signal::BandPass& band) const {
    // From the response: the spindles move as the target says they do when the drive is right.
    const Eigen::MatrixXd target_spindle = spindle(desired);
    const Eigen::MatrixXd* z = from_response_ ? &target_spindle : nullptr;
    const Eigen::VectorXd w2 = desired.colwise().squaredNorm().cwiseInverse().transpose() * static_cast<double>(desired.rows());
    auto cost = [&](const Eigen::MatrixXd& r) { return (r * w2.cwiseSqrt().asDiagonal()).squaredNorm(); };
    Eigen::MatrixXd r = desired - predict(u, z);
    double now = cost(r);
    const double first = now;
    double mu = -1;
    for (int s = 0; s < steps; ++s) {
      const Tangent J(*this, u, z);
      const Eigen::MatrixXd b = J.apply_transpose(Eigen::MatrixXd(r * w2.asDiagonal()));
      if (mu < 0) {  // scale the damping to the normal matrix: lambda x |J^T W^2 J b| / |b|
        const Eigen::MatrixXd Jb = J.apply_transpose(Eigen::MatrixXd(J.apply(b) * w2.asDiagonal()));
        mu = lambda * Jb.norm() / b.norm();
      }
      auto normal = [&](const Eigen::MatrixXd& x) {
        return Eigen::MatrixXd(J.apply_transpose(Eigen::MatrixXd(J.apply(x) * w2.asDiagonal())) + mu * x);
      };
      const Eigen::MatrixXd x = control::conjugate_gradient(normal, b, cg, 1e-5).x;
      const Eigen::MatrixXd trial = u + signal::band_pass(x, fs_, band);
      const Eigen::MatrixXd r_trial = desired - predict(trial, z);
      const double c = cost(r_trial);
      if (c < now) {
        u = trial;
        r = r_trial;
        now = c;
        mu /= 3;
      } else {
        mu *= 4;
      }
    }
    std::printf("  lift model: first drive solved in %d steps, model cost %.4g -> %.4g (model max m_i %.4f)\n", steps, first, now,
                signal::rms_error_ratio(desired, Eigen::MatrixXd(desired - r)).maxCoeff());
    return u;
  }

 private:
  static Eigen::MatrixXd augmented(const Eigen::MatrixXd& u, const Eigen::MatrixXd& l) {
    Eigen::MatrixXd out(u.rows(), u.cols() + l.cols());
    out << u, l;
    return out;
  }

  limits::ForwardModel h_;
  std::unique_ptr<limits::ForwardModel> aug_;
  double fs_;
  Eigen::Index n_;
  bool from_response_;
  double servo_hz_ = 0;
  double delta_ = 0, best_delta_ = 0;
};

// Any strategy's iterations, started from the drive solved through the lift model.
class LiftFirst : public WrappedStrategy {
 public:
  LiftFirst(std::shared_ptr<control::Strategy> inner, std::shared_ptr<const LiftModel> model, control::InverseFn inverse, int steps,
            int cg, double lambda, signal::BandPass band)
      : WrappedStrategy(std::move(inner)), model_(std::move(model)), inverse_(std::move(inverse)), steps_(steps), cg_(cg), lambda_(lambda),
        band_(band) {}
  signal::TimeHistory first_drive(const signal::TimeHistory& desired) override {
    WrappedStrategy::first_drive(desired);  // the strategy's own set-up
    signal::TimeHistory d = inverse_(desired);
    d.data() = model_->solve(desired.data(), signal::band_pass(d.data(), d.sample_rate(), band_), steps_, cg_, lambda_, band_);
    return d;
  }

 private:
  std::shared_ptr<const LiftModel> model_;
  control::InverseFn inverse_;
  int steps_, cg_;
  double lambda_;
  signal::BandPass band_;
};

}  // namespace rigdrive::bench
