#pragma once
// The composite forward model made local to the event (issue 16, bench strategy gn-local): in
// @event's stretch stages, F(u) = H * u + g(phi_u) with g an SVR trained only on short plays of
// the stretch around the current drive (the stage's own short play of it, plus a few random
// perturbations of the drive there), and gn's Levenberg-Marquardt step on the window with J = H +
// dg/du along the drive. A finite-difference tangent (oracle-rig) buys one J v per short play;
// each short play here gives g every sample of the stretch, so far fewer plays may do. Whether the
// SVR's kernel gradient is the plant's tangent there is measured (`check`) against the plant's
// exact J v, beside H alone and the short plays' finite difference.

#include "basin_probes.hpp"
#include "short_play.hpp"

#include "rigdrive/control/composite.hpp"
#include "rigdrive/control/conjugate_gradient.hpp"
#include "rigdrive/control/forward_composite.hpp"
#include "rigdrive/control/regressor.hpp"
#include "rigdrive/signal/filter.hpp"
#include "rigdrive/signal/metrics.hpp"
#include "rigdrive/svr/train.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>
#include <random>
#include <vector>

namespace rigdrive::bench {

struct LocalTangentOptions {
  int perturbations = 4;   // random short plays per stage, beside the stage's own of the current drive
  double step = 0.03;      // their size, a share of the drive's RMS on the stretch
  bool svr = true;         // false: J = H alone on the window (the control)
  control::RegressorWindow window{.first_lag = -24, .last_lag = 0, .stride = 3};
  svr::TrainOptions train;  // C, epsilon, kernel (gamma <= 0: 1 / inputs)
  Eigen::Index max_points = 3000;  // the newest short plays' rows first, strided to fit
  double lambda = 1e-3;     // LM damping, as gn's: mu = lambda x H's mean energy gain under W
  int cg = 100;
  int check = 3;            // directions of the tangent check per stage (0: none); uncounted plays
  // > 0: the sample's time is one more input of g, so that the kernel's length in time is this
  // [s] and g is a function of the drive's window near each instant of the trajectory, not one
  // function of the window along the whole stretch (the plant's state holds more than the
  // window's few lags of drive); the current drive's residual is then subtracted from the targets (a function of time
  // alone, which leaves g's gradient in the drive unchanged). 0: the drive's window alone.
  double time_s = 0.0;
  double phi_len = 0.3;  // with time_s: the kernel's length in the drive's window, in each input's std
  // Also checked, when set: H plus another g (gn's, trained on the noise run: the full-record model).
  std::shared_ptr<const control::NonlinearPart> reference;
};

// J du = H du + G(t) phi_du(t): H the forward FIR, G(t) g's gradient in the drive's window at the
// drive's phi(t) (time held), on a sub-record. The model's inputs are [phi, time] when it has one
// more input than phi (LocalTangentOptions::time_s).
class LocalJacobian {
 public:
  LocalJacobian(const sysid::InverseFir& forward, const Eigen::MatrixXd& drive, const control::NonlinearPart* g, const Eigen::VectorXd& time_input)
      : H_(forward, drive, nullptr), lags_(g ? g->window.lags() : std::vector<int>{}), samples_(drive.rows()), n_(drive.cols()) {
    if (!g) return;
    const Eigen::Index nl = static_cast<Eigen::Index>(lags_.size()), inputs = g->model.n_inputs();
    std::vector<Eigen::Index> all(static_cast<std::size_t>(samples_));
    for (Eigen::Index t = 0; t < samples_; ++t) all[static_cast<std::size_t>(t)] = t;
    const Eigen::MatrixXd phi = control::build_regressors(drive, g->window, all);
    Eigen::VectorXd x(inputs);
    G_.resize(static_cast<std::size_t>(samples_));
    for (Eigen::Index t = 0; t < samples_; ++t) {
      x.head(nl * n_) = phi.row(t).transpose();
      if (inputs > nl * n_) x[inputs - 1] = time_input[t];
      G_[static_cast<std::size_t>(t)] = (g->target_scale.asDiagonal() * g->model.gradient(x)).leftCols(nl * n_);
    }
  }
  Eigen::MatrixXd apply(const Eigen::MatrixXd& du) const {
    Eigen::MatrixXd out = H_.apply(du);
    if (G_.empty()) return out;
    const Eigen::MatrixXd phi = regressors(du);
    for (Eigen::Index t = 0; t < samples_; ++t) out.row(t) += (G_[static_cast<std::size_t>(t)] * phi.row(t).transpose()).transpose();
    return out;
  }
  Eigen::MatrixXd apply_transpose(const Eigen::MatrixXd& w) const {
    Eigen::MatrixXd out = H_.apply_transpose(w);
    const auto nl = static_cast<Eigen::Index>(lags_.size());
    for (std::size_t t = 0; t < G_.size(); ++t) {
      const Eigen::VectorXd v = G_[t].transpose() * w.row(static_cast<Eigen::Index>(t)).transpose();
      for (Eigen::Index j = 0; j < n_; ++j) {
        for (Eigen::Index l = 0; l < nl; ++l) {
          const Eigen::Index k = static_cast<Eigen::Index>(t) + lags_[static_cast<std::size_t>(l)];
          if (k >= 0 && k < samples_) out(k, j) += v[j * nl + l];
        }
      }
    }
    return out;
  }

 private:
  Eigen::MatrixXd regressors(const Eigen::MatrixXd& du) const {  // phi_du(t), zero beyond the sub-record
    const auto nl = static_cast<Eigen::Index>(lags_.size());
    Eigen::MatrixXd phi(samples_, nl * n_);
    for (Eigen::Index t = 0; t < samples_; ++t)
      for (Eigen::Index j = 0; j < n_; ++j)
        for (Eigen::Index l = 0; l < nl; ++l) {
          const Eigen::Index k = t + lags_[static_cast<std::size_t>(l)];
          phi(t, j * nl + l) = (k >= 0 && k < samples_) ? du(k, j) : 0.0;
        }
    return phi;
  }
  control::ForwardJacobian H_;
  std::vector<int> lags_;
  std::vector<Eigen::MatrixXd> G_;
  Eigen::Index samples_, n_;
};

// Only in stretch stages judged by short plays (staged_iterate's by_short): then best_response
// holds, on [from, end), the short play of best_drive with the probes' own lead-in and ramp.
class LocalTangentGaussNewton : public OracleNewton {
 public:
  LocalTangentGaussNewton(std::unique_ptr<sim::Plant> plant, control::InverseFn inverse, const sysid::InverseFir& forward,
                          LocalTangentOptions options)
      : OracleNewton(std::move(plant), std::move(inverse), 1, 1e-6), forward_(forward), o_(std::move(options)) {}

  signal::TimeHistory propose(const signal::TimeHistory& desired, const signal::TimeHistory& best_drive,
                              const signal::TimeHistory& best_response) override {
    if (!in_stretch()) return OracleNewton::propose(desired, best_drive, best_response);
    const auto t0 = std::chrono::steady_clock::now();
    const double fs = best_drive.sample_rate();
    Eigen::Index first = 0, from = 0, end = 0, ramp = 0;
    stretch_rows(fs, first, from, end, ramp);
    const Eigen::Index lo = std::max<Eigen::Index>(0, first), len = end - lo;
    if (window_from() != pass_from_) {  // a new pass: the last pass's plays were of another stretch
      records_.clear();
      pass_from_ = window_from();
    }
    const Eigen::VectorXd mask = window_mask(best_drive.samples(), from, end, static_cast<Eigen::Index>(std::lround(0.05 * fs)));
    const Eigen::MatrixXd& u = best_drive.data();
    const double u_norm = u.middleRows(from, end - from).norm();
    auto direction = [&]() {  // random, in the correction band, on the window, |v| = step |u| there
      Eigen::MatrixXd v(u.rows(), u.cols());
      std::normal_distribution<double> n01(0.0, 1.0);
      for (Eigen::Index c = 0; c < v.cols(); ++c)
        for (Eigen::Index t = 0; t < v.rows(); ++t) v(t, c) = (t >= lo && t < end) ? n01(rng_) : 0.0;
      v = mask.asDiagonal() * signal::band_pass(v, fs, {.f_low_hz = 0.5, .f_high_hz = 50.0, .transition_hz = 0.5});
      return Eigen::MatrixXd(o_.step * u_norm / std::max(v.middleRows(from, end - from).norm(), 1e-300) * v);
    };
    current_ = records_.size();
    records_.push_back({u, best_response.data() - forward_.apply(u)});
    const Eigen::VectorXd noise_scale = signal::rms(best_response);
    for (int p = 0; p < o_.perturbations && o_.svr; ++p) {
      signal::TimeHistory up = best_drive;
      last_trained_ = direction();
      up.data() += last_trained_;
      Eigen::MatrixXd y = best_response.data();
      y.middleRows(lo, len) = probe_short(up, first, from, end, ramp, noise_scale).middleRows(lo, len);
      records_.push_back({up.data(), y - forward_.apply(up.data())});
    }
    std::optional<control::NonlinearPart> g;
    Eigen::Index points = 0, svs = 0;
    double train_s = 0;
    if (o_.svr) {
      g = train_local(from, end, points, svs, train_s);
    }
    // LM on the window: min |C W (e - J M x)|^2 + mu |x|^2, du = M x, on rows [lo, end) (du is 0
    // before `from`, so the FIR's zero state at lo is exact).
    const LocalJacobian J(forward_, u.middleRows(lo, len), g ? &*g : nullptr, time_input(lo, len));
    const Eigen::VectorXd m = mask.segment(lo, len);
    Eigen::VectorXd c = time_weight().segment(lo, len);
    c.head(from - lo).setZero();
    const Eigen::VectorXd w = signal::rms(desired).cwiseInverse(), w2 = w.array().square();
    double s = 0.0;
    for (int i = 0; i < forward_.taps(); ++i) s += (w.asDiagonal() * forward_.tap(i)).squaredNorm();
    const double mu = o_.lambda * s / static_cast<double>(u.cols());
    const Eigen::VectorXd c2 = c.array().square();
    auto normal = [&](const Eigen::MatrixXd& x) -> Eigen::MatrixXd {
      const Eigen::MatrixXd r = c2.asDiagonal() * J.apply(m.asDiagonal() * x) * w2.asDiagonal();
      return Eigen::MatrixXd(m.asDiagonal() * J.apply_transpose(r) + mu * x);
    };
    const Eigen::MatrixXd e = (desired.data() - best_response.data()).middleRows(lo, len);
    const Eigen::MatrixXd b = m.asDiagonal() * J.apply_transpose(Eigen::MatrixXd(c2.asDiagonal() * e * w2.asDiagonal()));
    const control::CgSolution cg = control::conjugate_gradient(normal, b, o_.cg, 1e-4);
    const double solve_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("      local tangent%s: %lld points from %zu short plays, %lld support vectors (%.2f s); %d CG, residual %.2g; probes so far "
                "%d short plays (%.0f s); %.2f s\n",
                o_.svr ? "" : " (H alone)", static_cast<long long>(points), records_.size(), static_cast<long long>(svs), train_s,
                cg.iterations, cg.relative_residual, short_plays().plays, short_plays().seconds, solve_s);
    if (o_.check > 0) check(best_drive, J, lo, from, end, ramp, direction);
    if (!adjoint_checked_ && g) {  // once: J^T is J's adjoint (<J x, y> = <x, J^T y>), random x and y
      adjoint_checked_ = true;
      const Eigen::MatrixXd x = Eigen::MatrixXd::Random(len, u.cols()), y = Eigen::MatrixXd::Random(len, best_response.channels());
      const double l = J.apply(x).cwiseProduct(y).sum(), r = x.cwiseProduct(J.apply_transpose(y)).sum();
      std::printf("      local tangent: adjoint check <J x, y> %.6g, <x, J^T y> %.6g (rel. difference %.1e)\n", l, r, std::abs(l - r) / std::abs(l));
    }
    signal::TimeHistory next = best_drive;
    next.data().middleRows(lo, len) += m.asDiagonal() * cg.x;
    return next;
  }

  // The tangent check's relative errors of J v on the stretch, summed over every check (composite,
  // H alone, short-play finite difference), and their count.
  struct CheckSums {
    double composite = 0, linear = 0, short_fd = 0, reference = 0;
    int count = 0;
  };
  const CheckSums& check_sums() const { return sums_; }

 private:
  struct Record {
    Eigen::MatrixXd drive, residual;  // whole-record shaped, the residual y - H u; valid on the stretch
  };

  // g on y - H u of the pass's short plays at rows [from, end), the newest first.
  control::NonlinearPart train_local(Eigen::Index from, Eigen::Index end, Eigen::Index& points, Eigen::Index& svs, double& seconds) {
    const Eigen::Index rows = end - from;
    const auto n_rec = static_cast<Eigen::Index>(records_.size());
    const Eigen::Index stride = std::max<Eigen::Index>(1, (n_rec * rows + o_.max_points - 1) / o_.max_points);
    std::vector<Eigen::Index> picked;
    for (Eigen::Index t = from; t < end; t += stride) picked.push_back(t);
    const auto per = static_cast<Eigen::Index>(picked.size());
    const Eigen::Index keep = std::min(n_rec, std::max<Eigen::Index>(1, o_.max_points / std::max<Eigen::Index>(per, 1)));
    const bool timed = o_.time_s > 0;
    const Eigen::Index lagged = o_.window.inputs(records_.front().drive.cols()), inputs = lagged + (timed ? 1 : 0);
    Eigen::MatrixXd X(keep * per, inputs), Y(keep * per, records_.front().residual.cols());
    const Record& now = records_[static_cast<std::size_t>(current_)];
    for (Eigen::Index k = 0; k < keep; ++k) {
      const Record& r = records_[static_cast<std::size_t>(n_rec - 1 - k)];
      X.middleRows(k * per, per).leftCols(lagged) = control::build_regressors(r.drive, o_.window, picked);
      for (Eigen::Index i = 0; i < per; ++i) {
        const Eigen::Index t = picked[static_cast<std::size_t>(i)];
        Y.row(k * per + i) = r.residual.row(t);
        if (timed) Y.row(k * per + i) -= now.residual.row(t);
        if (timed) X(k * per + i, inputs - 1) = time_input_at(t);
      }
    }
    control::NonlinearPart part;
    part.window = o_.window;
    part.target_scale = (Y.rowwise() - Y.colwise().mean()).colwise().norm() / std::sqrt(static_cast<double>(std::max<Eigen::Index>(1, Y.rows())));
    for (Eigen::Index j = 0; j < part.target_scale.size(); ++j)
      if (!(part.target_scale[j] > 0)) part.target_scale[j] = 1.0;
    svr::TrainReport report;
    if (timed) {
      // The scaling is put into the model afterwards, so that it takes raw inputs.
      // With gamma 1 the kernel is exp(-|dz|^2): a length of time_s in time, and of phi_len of
      // each drive input's std in the drive's window (the perturbations must be resolvable).
      svr::Standardization z = svr::Standardization::fit(X);
      z.scale.head(lagged) *= o_.phi_len;
      z.scale[inputs - 1] = o_.time_s;
      svr::TrainOptions t = o_.train;
      t.standardize = false;
      t.kernel.gamma = 1.0;
      part.model = svr::train(z.apply(X), Y * part.target_scale.cwiseInverse().asDiagonal(), t, &report);
      part.model.standardization = z;
    } else {
      part.model = svr::train(X, Y * part.target_scale.cwiseInverse().asDiagonal(), o_.train, &report);
    }
    fit_ = (part.model.predict_rows(X) - Y * part.target_scale.cwiseInverse().asDiagonal()).norm() /
           (Y * part.target_scale.cwiseInverse().asDiagonal()).norm();
    points = X.rows();
    svs = report.support_vectors;
    seconds = report.seconds;
    return part;
  }

  // J v on [from, end) against the plant's exact tangent (full plays at a 1e-6 step through the
  // private plant copy), for the composite J, H alone and the short plays' finite difference at
  // `step` (what oracle-rig measures). Diagnostic: these plays are not counted.
  template <class Direction>
  void check(const signal::TimeHistory& u, const LocalJacobian& J, Eigen::Index lo, Eigen::Index from, Eigen::Index end,
             Eigen::Index ramp, Direction& direction) {
    const control::ForwardJacobian H(forward_, u.data().middleRows(lo, end - lo), nullptr);
    const Eigen::MatrixXd y0 = plant_rig().play(u).data();
    const Eigen::MatrixXd ys0 = short_play(plant_rig(), u, lo, from, end, ramp, nullptr);  // lo: the lead-in's start, clamped at 0
    double ec = 0, eh = 0, es = 0, eg = 0, er = 0;
    std::optional<control::ForwardJacobian> R;
    if (o_.reference) R.emplace(forward_, u.data().middleRows(lo, end - lo), o_.reference.get());
    double in_sample = -1, in_sample_h = -1;
    for (int k = 0; k <= o_.check; ++k) {
      // k == check: the last perturbation trained on (in sample: does g's gradient fit its own data?)
      if (k == o_.check && last_trained_.rows() != u.samples()) break;
      const Eigen::MatrixXd v = k < o_.check ? direction() : last_trained_;
      const double h = 1e-6 * u.data().norm() / v.norm();
      signal::TimeHistory ut = u, us = u;
      ut.data() += h * v;
      us.data() += v;
      const Eigen::MatrixXd exact = ((plant_rig().play(ut).data() - y0) / h).middleRows(from, end - from);
      const Eigen::MatrixXd vs = v.middleRows(lo, end - lo);
      const Eigen::MatrixXd jc = J.apply(vs).bottomRows(end - from), jh = H.apply(vs).bottomRows(end - from);
      const Eigen::MatrixXd fd = (short_play(plant_rig(), us, lo, from, end, ramp, nullptr) - ys0).bottomRows(end - from);
      const double ref = exact.norm();
      if (k == o_.check) {  // against the short-play difference it was trained on
        in_sample = (jc - fd).norm() / fd.norm();
        in_sample_h = (jh - fd).norm() / fd.norm();
        break;
      }
      ec += (jc - exact).norm() / ref;
      eg += (jc - jh).norm() / ref;
      if (R) er += (R->apply(vs).bottomRows(end - from) - exact).norm() / ref;
      eh += (jh - exact).norm() / ref;
      es += (fd - exact).norm() / ref;
    }
    const double n = o_.check;
    sums_.composite += ec / n;
    sums_.linear += eh / n;
    sums_.short_fd += es / n;
    ++sums_.count;
    std::printf("      tangent check (%d directions, on the stretch): |J v - exact| / |exact| composite %.3f, H alone %.3f, short-play "
                "difference at %.0f %% %.3f; |dg/du v| / |exact| %.3f, g's fit error %.3f\n",
                o_.check, ec / n, eh / n, 100 * o_.step, es / n, eg / n, fit_);
    if (in_sample >= 0) {
      std::printf("      in sample, along the last perturbation trained on, against its short-play difference: composite %.3f, H alone %.3f\n",
                  in_sample, in_sample_h);
    }
    if (R) std::printf("      tangent check: H plus the noise run's g (gn's full-record model) %.3f\n", er / n);
    sums_.reference += er / n;
  }

  // The time input at row t of the whole record [s] (scaled in train_local).
  double time_input_at(Eigen::Index t) const { return static_cast<double>(t) / forward_.sample_rate(); }
  Eigen::VectorXd time_input(Eigen::Index lo, Eigen::Index len) const {
    Eigen::VectorXd x(len);
    for (Eigen::Index t = 0; t < len; ++t) x[t] = time_input_at(lo + t);
    return x;
  }

  const sysid::InverseFir& forward_;
  LocalTangentOptions o_;
  std::vector<Record> records_;
  std::size_t current_ = 0;  // the current drive's record (the stage's own short play)
  double pass_from_ = -2;
  std::mt19937 rng_{29};
  CheckSums sums_;
  double fit_ = 0;
  Eigen::MatrixXd last_trained_;  // the last perturbation g was trained with (the check's in-sample direction)
  bool adjoint_checked_ = false;  // g's relative error on its training targets (the last training)
};

}  // namespace rigdrive::bench
