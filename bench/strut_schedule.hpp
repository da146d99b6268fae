#pragma once
// A Jacobian that knows the suspension's state (issue 16, bench_composite_iteration gn-strut):
// the basin near 0.105 needs the struts' asymmetric damping and their stops, so the forward
// model H gets a correction switched per sample and per spindle by the strut's state,
// compression, rebound or in a stop, each state's FIR fitted to what H leaves of the noise run
// on the samples in that state (on H's residual, so that unswitched it stays near H alone).
// The state is estimated from what a rig measures: the spindle acceleration integrated to a
// velocity and a displacement above `high_pass_hz` (the body barely moves there, so the axle's
// motion stands for the strut's). The plant does not expose its struts, so no plant-read upper
// bound is offered. Optionally the model is also gated by each tire's contact, read from a plant
// copy as gn-gated does (a diagnostic). Levenberg-Marquardt on the measured error as gn-gated.

#include "contact_map.hpp"

#include "rigdrive/control/conjugate_gradient.hpp"
#include "rigdrive/control/forward_composite.hpp"
#include "rigdrive/control/iteration.hpp"
#include "rigdrive/signal/filter.hpp"
#include "rigdrive/signal/metrics.hpp"
#include "rigdrive/sim/plant.hpp"

#include <Eigen/Dense>

#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

namespace rigdrive::bench {

struct StrutStateOptions {
  double high_pass_hz = 1.0;  // below it the body's motion is mixed in; dropped
  double bump_m = 0.05;       // compression beyond it: in the bump stop (the design clearance)
  double rebound_m = 0.07;    // extension beyond it: in the rebound stop
  bool stops = true;          // false: two states only (compression, rebound)
  bool switched = true;       // false: one state everywhere (the same FIR unswitched, the control)
};

// Per sample and response channel (a spindle): 0 compression, 1 rebound, 2 in a stop.
inline Eigen::MatrixXi strut_states(const Eigen::MatrixXd& spindle_acc, double fs, const StrutStateOptions& o) {
  const Eigen::Index n = spindle_acc.rows();
  Eigen::MatrixXd v(n, spindle_acc.cols()), d(n, spindle_acc.cols());
  v.row(0).setZero();
  for (Eigen::Index t = 1; t < n; ++t) v.row(t) = v.row(t - 1) + 0.5 * (spindle_acc.row(t) + spindle_acc.row(t - 1)) / fs;
  v = signal::band_pass(v, fs, {o.high_pass_hz, 0.0, 0.5});
  d.row(0).setZero();
  for (Eigen::Index t = 1; t < n; ++t) d.row(t) = d.row(t - 1) + 0.5 * (v.row(t) + v.row(t - 1)) / fs;
  d = signal::band_pass(d, fs, {o.high_pass_hz, 0.0, 0.5});
  Eigen::MatrixXi s(n, spindle_acc.cols());
  for (Eigen::Index t = 0; t < n; ++t) {
    for (Eigen::Index j = 0; j < s.cols(); ++j) {
      if (!o.switched) {
        s(t, j) = 0;
        continue;
      }
      s(t, j) = v(t, j) > 0 ? 0 : 1;
      if (o.stops && (d(t, j) > o.bump_m || d(t, j) < -o.rebound_m)) s(t, j) = 2;
    }
  }
  return s;
}

// y_j(t) = sum_k H^{s_j(t)}_j[k] u(t-k): one causal FIR per state, switched per output sample.
class SwitchedFir {
 public:
  static constexpr int kStates = 3;
  // Least squares per state and output on the samples in that state (ridge `ridge` x the mean
  // diagonal, so that a rarely visited state falls back towards zero gain, not to noise).
  SwitchedFir(const Eigen::MatrixXd& u, const Eigen::MatrixXd& y, const Eigen::MatrixXi& states, int taps, double ridge)
      : taps_(taps), inputs_(u.cols()), outputs_(y.cols()) {
    const Eigen::Index p = taps * inputs_;
    h_.assign(kStates * outputs_, Eigen::VectorXd::Zero(p));
    // A state seen in fewer than 10 samples per tap (the stops, on a noise run that seldom reaches
    // them) gets the FIR of all samples, not a noisy or zero gain.
    const long enough = 10 * static_cast<long>(p);
    for (Eigen::Index j = 0; j < outputs_; ++j) {
      Eigen::VectorXd pooled;
      for (int s = -1; s < kStates; ++s) {
        Eigen::MatrixXd A = Eigen::MatrixXd::Zero(p, p);
        Eigen::VectorXd b = Eigen::VectorXd::Zero(p);
        Eigen::VectorXd x(p);
        long count = 0;
        for (Eigen::Index t = taps - 1; t < u.rows(); ++t) {
          if (s >= 0 && states(t, j) != s) continue;
          for (int k = 0; k < taps; ++k) x.segment(k * inputs_, inputs_) = u.row(t - k).transpose();
          A.selfadjointView<Eigen::Lower>().rankUpdate(x);
          b += y(t, j) * x;
          ++count;
        }
        if (s >= 0) counts_.push_back(count);
        if (s >= 0 && count < enough) {
          h_[static_cast<std::size_t>(s * outputs_ + j)] = pooled;
          continue;
        }
        A = A.selfadjointView<Eigen::Lower>();
        A.diagonal().array() += ridge * A.diagonal().mean() + 1e-300;
        (s < 0 ? pooled : h_[static_cast<std::size_t>(s * outputs_ + j)]) = A.ldlt().solve(b);
      }
    }
  }
  long count(int s, Eigen::Index j) const { return counts_[static_cast<std::size_t>(j * kStates + s)]; }

  // J du along a fixed state sequence.
  Eigen::MatrixXd apply(const Eigen::MatrixXd& du, const Eigen::MatrixXi& states) const {
    Eigen::MatrixXd out = Eigen::MatrixXd::Zero(du.rows(), outputs_);
    for (Eigen::Index t = 0; t < du.rows(); ++t) {
      for (Eigen::Index j = 0; j < outputs_; ++j) {
        const Eigen::VectorXd& h = tap_vector(states(t, j), j);
        double acc = 0;
        for (int k = 0; k < taps_ && k <= t; ++k) acc += h.segment(k * inputs_, inputs_).dot(du.row(t - k));
        out(t, j) = acc;
      }
    }
    return out;
  }
  Eigen::MatrixXd apply_transpose(const Eigen::MatrixXd& w, const Eigen::MatrixXi& states) const {
    Eigen::MatrixXd out = Eigen::MatrixXd::Zero(w.rows(), inputs_);
    for (Eigen::Index t = 0; t < w.rows(); ++t) {
      for (Eigen::Index j = 0; j < outputs_; ++j) {
        const Eigen::VectorXd& h = tap_vector(states(t, j), j);
        for (int k = 0; k < taps_ && k <= t; ++k) out.row(t - k) += w(t, j) * h.segment(k * inputs_, inputs_).transpose();
      }
    }
    return out;
  }
 private:
  const Eigen::VectorXd& tap_vector(int s, Eigen::Index j) const { return h_[static_cast<std::size_t>(s * outputs_ + j)]; }
  int taps_;
  Eigen::Index inputs_, outputs_;
  std::vector<Eigen::VectorXd> h_;
  std::vector<long> counts_;
};

// Gauss-Newton through the switched FIR along the best play's estimated strut states.
class StrutGaussNewton : public control::Strategy {
 public:
  StrutGaussNewton(const sysid::InverseFir& forward, const Eigen::MatrixXd& noise, const Eigen::MatrixXd& noise_response, double fs,
                   control::InverseFn first, StrutStateOptions states, int taps, double ridge, double lambda, int cg,
                   std::unique_ptr<sim::Plant> contact_plant)
      : forward_(forward), fs_(fs), states_(states), first_(std::move(first)), lambda_(lambda), cg_(cg),
        contact_plant_(std::move(contact_plant)),
        model_(noise, noise_response - control::ForwardJacobian(forward, noise, nullptr).apply(noise),
               strut_states(noise_response, fs, states), taps, ridge) {
    const Eigen::MatrixXi s = strut_states(noise_response, fs, states);
    const Eigen::MatrixXd h = control::ForwardJacobian(forward, noise, nullptr).apply(noise);
    const Eigen::MatrixXd fit = h + model_.apply(noise, s);
    std::printf("  gn-strut: H's fit of the noise run, max m_i %.4f\n", signal::rms_error_ratio(noise_response, h).maxCoeff());
    std::printf("  gn-strut: noise run's samples in compression / rebound / a stop:");
    for (Eigen::Index j = 0; j < noise_response.cols(); ++j) {
      std::printf("  %ld / %ld / %ld", model_.count(0, j), model_.count(1, j), model_.count(2, j));
    }
    std::printf("; switched FIR's fit there, max m_i %.4f\n", signal::rms_error_ratio(noise_response, fit).maxCoeff());
    // The transpose is the adjoint along the noise run's states: <J x, w> = <x, J^T w>.
    const Eigen::MatrixXd x = Eigen::MatrixXd::Random(noise.rows(), noise.cols()), w = Eigen::MatrixXd::Random(noise.rows(), noise_response.cols());
    const double left = model_.apply(x, s).cwiseProduct(w).sum(), right = x.cwiseProduct(model_.apply_transpose(w, s)).sum();
    std::printf("  gn-strut: adjoint check |<Jx,w> - <x,J^T w>| / |<Jx,w>| = %.2g\n", std::abs(left - right) / std::abs(left));
  }
  std::string name() const override { return contact_plant_ ? "gauss-newton-strut-gated" : "gauss-newton-strut"; }
  signal::TimeHistory first_drive(const signal::TimeHistory& desired) override {
    weights_ = signal::rms(desired).cwiseInverse();
    return first_(desired);
  }
  signal::TimeHistory propose(const signal::TimeHistory& desired, const signal::TimeHistory& best_drive,
                              const signal::TimeHistory& best_response) override {
    const Eigen::MatrixXi s = strut_states(best_response.data(), fs_, states_);
    const Eigen::MatrixXd contact = contact_plant_ ? Eigen::MatrixXd((1.0 - flight_map(*contact_plant_, best_drive, 0).array()).matrix())
                                                   : Eigen::MatrixXd::Ones(best_drive.samples(), best_drive.channels());
    const control::ForwardJacobian H(forward_, best_drive.data(), nullptr);
    double energy = 0.0;
    for (int i = 0; i < forward_.taps(); ++i) energy += (weights_.asDiagonal() * forward_.tap(i)).squaredNorm();
    const double mu = lambda_ * energy / static_cast<double>(best_drive.channels());
    auto J = [&](const Eigen::MatrixXd& du) { return Eigen::MatrixXd(H.apply(du) + model_.apply(du, s)); };
    auto JT = [&](const Eigen::MatrixXd& w) { return Eigen::MatrixXd(H.apply_transpose(w) + model_.apply_transpose(w, s)); };
    const Eigen::VectorXd w2 = weights_.array().square();
    auto normal = [&](const Eigen::MatrixXd& x) -> Eigen::MatrixXd {
      const Eigen::MatrixXd y = J(x.cwiseProduct(contact)) * w2.asDiagonal();
      return Eigen::MatrixXd(JT(y).cwiseProduct(contact) + mu * x);
    };
    const Eigen::MatrixXd e = desired.data() - best_response.data();
    const Eigen::MatrixXd b = JT(Eigen::MatrixXd(e * w2.asDiagonal())).cwiseProduct(contact);
    const Eigen::MatrixXd x = control::conjugate_gradient(normal, b, cg_, 1e-4).x;
    long in_state[3] = {0, 0, 0};
    for (Eigen::Index t = 0; t < s.rows(); ++t) {
      for (Eigen::Index j = 0; j < s.cols(); ++j) ++in_state[s(t, j)];
    }
    std::printf("      gn-strut: best play's samples in compression / rebound / a stop %ld / %ld / %ld\n", in_state[0], in_state[1],
                in_state[2]);
    signal::TimeHistory out = best_drive;
    out.data() += x;
    return out;
  }

 private:
  const sysid::InverseFir& forward_;
  double fs_;
  StrutStateOptions states_;
  control::InverseFn first_;
  double lambda_;
  int cg_;
  std::unique_ptr<sim::Plant> contact_plant_;
  SwitchedFir model_;
  Eigen::VectorXd weights_;
};

}  // namespace rigdrive::bench
