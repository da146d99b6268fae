#include "rigdrive/control/forward_composite.hpp"

#include "rigdrive/control/conjugate_gradient.hpp"
#include "rigdrive/signal/metrics.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace rigdrive::control {

ForwardJacobian::ForwardJacobian(const sysid::InverseFir& forward, const Eigen::MatrixXd& drive, const NonlinearPart* residual)
    : forward_(forward), samples_(drive.rows()), n_(drive.cols()), m_(forward.drives()) {
  if (forward.kmin() != 0) throw std::invalid_argument("gauss-newton: the forward FIR must start at lag 0");
  if (forward.responses() != n_) {
    throw std::invalid_argument("gauss-newton: the forward FIR reads " + std::to_string(forward.responses()) +
                                " drive channels, the drive has " + std::to_string(n_));
  }
  if (!residual) return;
  lags_ = residual->window.lags();
  const std::vector<int>& lags = lags_;
  const auto inputs = static_cast<Eigen::Index>(lags.size()) * n_;
  if (residual->model.n_inputs() != inputs || residual->target_scale.size() != m_) {
    throw std::invalid_argument("gauss-newton: the residual model does not fit the drive (inputs) or the responses (outputs)");
  }
  gradient_.resize(static_cast<std::size_t>(samples_));
  Eigen::VectorXd phi(inputs);
  for (Eigen::Index t = 0; t < samples_; ++t) {
    for (Eigen::Index j = 0; j < n_; ++j) {
      for (std::size_t l = 0; l < lags.size(); ++l) {
        const Eigen::Index k = t + lags[l];
        phi[j * static_cast<Eigen::Index>(lags.size()) + static_cast<Eigen::Index>(l)] = (k >= 0 && k < samples_) ? drive(k, j) : 0.0;
      }
    }
    gradient_[static_cast<std::size_t>(t)] = residual->target_scale.asDiagonal() * residual->model.gradient(phi);
  }
}

Eigen::MatrixXd ForwardJacobian::base(const Eigen::MatrixXd& du) const {
  Eigen::MatrixXd out = forward_.apply(du);
  if (gradient_.empty()) return out;
  const auto nl = static_cast<Eigen::Index>(lags_.size());
  Eigen::VectorXd phi(nl * n_);
  for (Eigen::Index t = 0; t < samples_; ++t) {
    for (Eigen::Index j = 0; j < n_; ++j) {
      for (Eigen::Index l = 0; l < nl; ++l) {
        const Eigen::Index k = t + lags_[static_cast<std::size_t>(l)];
        phi[j * nl + l] = (k >= 0 && k < samples_) ? du(k, j) : 0.0;
      }
    }
    out.row(t) += (gradient_[static_cast<std::size_t>(t)] * phi).transpose();
  }
  return out;
}

Eigen::MatrixXd ForwardJacobian::base_transpose(const Eigen::MatrixXd& w) const {
  // (H^T w)(k) = sum_i H(i)^T w(k + i): the FIR's adjoint is a correlation.
  Eigen::MatrixXd out = Eigen::MatrixXd::Zero(samples_, n_);
  for (int i = 0; i < forward_.taps(); ++i) {
    const Eigen::Index len = samples_ - i;
    if (len <= 0) break;
    out.topRows(len).noalias() += w.middleRows(i, len) * forward_.tap(i);
  }
  if (gradient_.empty()) return out;
  const auto nl = static_cast<Eigen::Index>(lags_.size());
  for (Eigen::Index t = 0; t < samples_; ++t) {
    const Eigen::VectorXd v = gradient_[static_cast<std::size_t>(t)].transpose() * w.row(t).transpose();
    for (Eigen::Index j = 0; j < n_; ++j) {
      for (Eigen::Index l = 0; l < nl; ++l) {
        const Eigen::Index k = t + lags_[static_cast<std::size_t>(l)];
        if (k >= 0 && k < samples_) out(k, j) += v[j * nl + l];
      }
    }
  }
  return out;
}

void ForwardJacobian::add_secants(const std::vector<Eigen::MatrixXd>& du, const std::vector<Eigen::MatrixXd>& dy,
                                  Eigen::Index segment_samples) {
  if (du.size() != dy.size()) throw std::invalid_argument("gauss-newton: one response difference per drive difference");
  if (segment_samples < 0) throw std::invalid_argument("gauss-newton: the secants' segment length must be >= 0");
  if (du.empty()) return;
  segment_ = segment_samples == 0 ? samples_ : std::min(segment_samples, samples_);
  secant_u_.clear();
  secant_r_.clear();
  for (std::size_t j = 0; j < du.size(); ++j) {
    if (du[j].rows() != samples_ || du[j].cols() != n_ || dy[j].rows() != samples_ || dy[j].cols() != m_) {
      throw std::invalid_argument("gauss-newton: a secant's shape does not fit the Jacobian");
    }
    secant_u_.push_back(du[j]);
    secant_r_.push_back(dy[j] - base(du[j]));
  }
  const auto p = static_cast<Eigen::Index>(du.size());
  secant_gram_inverse_.clear();
  for (Eigen::Index first = 0; first < samples_; first += segment_) {
    const Eigen::Index len = std::min(segment_, samples_ - first);
    Eigen::MatrixXd gram(p, p);
    for (Eigen::Index a = 0; a < p; ++a) {
      for (Eigen::Index b = 0; b <= a; ++b) {
        gram(a, b) = gram(b, a) = secant_u_[static_cast<std::size_t>(a)].middleRows(first, len).cwiseProduct(
                                      secant_u_[static_cast<std::size_t>(b)].middleRows(first, len)).sum();
      }
    }
    // A small ridge keeps nearly parallel steps (or a segment they hardly touch) from blowing the
    // correction up.
    gram.diagonal().array() += 1e-9 * gram.diagonal().maxCoeff() + 1e-300;
    secant_gram_inverse_.push_back(gram.inverse());
  }
}

// sum over segments s: to|_s += sum_j c_s[j] to_j|_s, c_s = G_s^-1 [<from_j|_s, x|_s>]_j.
void ForwardJacobian::add_secant_term(const std::vector<Eigen::MatrixXd>& from, const std::vector<Eigen::MatrixXd>& to,
                                      const Eigen::MatrixXd& x, Eigen::MatrixXd& out) const {
  const auto p = static_cast<Eigen::Index>(from.size());
  std::size_t s = 0;
  for (Eigen::Index first = 0; first < samples_; first += segment_, ++s) {
    const Eigen::Index len = std::min(segment_, samples_ - first);
    Eigen::VectorXd dots(p);
    for (Eigen::Index j = 0; j < p; ++j) dots[j] = from[static_cast<std::size_t>(j)].middleRows(first, len).cwiseProduct(x.middleRows(first, len)).sum();
    const Eigen::VectorXd c = secant_gram_inverse_[s] * dots;
    for (Eigen::Index j = 0; j < p; ++j) out.middleRows(first, len) += c[j] * to[static_cast<std::size_t>(j)].middleRows(first, len);
  }
}

Eigen::MatrixXd ForwardJacobian::apply(const Eigen::MatrixXd& du) const {
  Eigen::MatrixXd out = base(du);
  if (!secant_u_.empty()) add_secant_term(secant_u_, secant_r_, du, out);
  return out;
}

Eigen::MatrixXd ForwardJacobian::apply_transpose(const Eigen::MatrixXd& w) const {
  Eigen::MatrixXd out = base_transpose(w);
  if (!secant_u_.empty()) add_secant_term(secant_r_, secant_u_, w, out);
  return out;
}

void add_forward_record(TrainingSet& training, const sysid::InverseFir& forward, const signal::TimeHistory& drive,
                        const signal::TimeHistory& response, bool identification_record) {
  // TrainingSet observes c - Hinv * a at phi_a; with the roles swapped that is y - H * u at phi_u.
  training.add_record(forward, response, drive, identification_record);
}

GaussNewtonForward::GaussNewtonForward(sysid::InverseFir forward, InverseFn first, TrainingSet training,
                                       GaussNewtonOptions options, Log log, std::string label)
    : forward_(std::move(forward)), first_(std::move(first)), training_(std::move(training)), options_(options),
      log_(std::move(log)), label_(std::move(label)) {
  if (forward_.kmin() != 0) throw std::invalid_argument(label_ + ": the forward FIR must start at lag 0 (causal)");
  if (!(options_.lambda > 0.0) || options_.cg_iterations < 1 || !(options_.cg_tolerance > 0.0) || options_.secants < 0 || options_.secant_segment_s < 0.0 ||
      options_.damping_order < 0 || options_.damping_order > 1) {
    throw std::invalid_argument(label_ + ": need lambda > 0, cg_iterations >= 1, cg_tolerance > 0, secants >= 0, secant_segment_s >= 0 and damping order 0 or 1");
  }
  for (int lag : training_.options().window.lags()) {
    if (lag > 0) throw std::invalid_argument(label_ + ": the residual model's window reads the drive ahead (lag " + std::to_string(lag) + " > 0)");
  }
  if (options_.residual_model && training_.size() > 0) residual_ = training_.train(log_);
}

signal::TimeHistory GaussNewtonForward::first_drive(const signal::TimeHistory& desired) {
  weights_ = signal::rms(desired);
  for (Eigen::Index j = 0; j < weights_.size(); ++j) {
    if (!(weights_[j] > 0.0)) throw std::invalid_argument(label_ + ": desired channel " + std::to_string(j) + " is zero throughout");
    weights_[j] = 1.0 / weights_[j];
  }
  return first_(desired);
}

void GaussNewtonForward::observe(const signal::TimeHistory& drive, const signal::TimeHistory& response) {
  plays_.emplace_back(drive.data(), response.data());
  const std::size_t keep = static_cast<std::size_t>(options_.secants) + 1;
  if (plays_.size() > keep) plays_.erase(plays_.begin(), plays_.end() - static_cast<std::ptrdiff_t>(keep));
  if (!options_.residual_model) return;
  add_forward_record(training_, forward_, drive, response, false);
  residual_ = training_.train(log_);
}

signal::TimeHistory GaussNewtonForward::propose(const signal::TimeHistory& desired, const signal::TimeHistory& best_drive,
                                                const signal::TimeHistory& best_response) {
  if (weights_.size() != desired.channels()) throw std::logic_error(label_ + ": propose before first_drive");
  const auto t0 = std::chrono::steady_clock::now();
  const Eigen::MatrixXd& u = best_drive.data();
  ForwardJacobian J(forward_, u, residual_ ? &*residual_ : nullptr);
  std::vector<Eigen::MatrixXd> du, dy;
  for (auto it = plays_.rbegin(); it != plays_.rend(); ++it) {
    if (static_cast<int>(du.size()) == options_.secants) break;
    if (it->first.rows() != u.rows() || (it->first - u).squaredNorm() == 0.0) continue;
    du.push_back(it->first - u);
    dy.push_back(it->second - best_response.data());
  }
  J.add_secants(du, dy, static_cast<Eigen::Index>(std::lround(options_.secant_segment_s * forward_.sample_rate())));

  // mu = lambda s, s H's mean energy gain per actuator under W.
  double s = 0.0;
  for (int i = 0; i < forward_.taps(); ++i) s += (weights_.asDiagonal() * forward_.tap(i)).squaredNorm();
  const double mu = options_.lambda * s / static_cast<double>(u.cols());
  const Eigen::VectorXd w2 = weights_.array().square();
  auto normal = [&](const Eigen::MatrixXd& x) -> Eigen::MatrixXd {
    Eigen::MatrixXd y = J.apply(x);
    y = y * w2.asDiagonal();
    Eigen::MatrixXd out = J.apply_transpose(y);
    if (options_.damping_order == 0) {
      out += mu * x;
    } else {
      // D^T D x with (D x)(k) = x(k) - x(k - 1), x(-1) = 0.
      Eigen::MatrixXd d = x;
      d.bottomRows(d.rows() - 1) -= x.topRows(x.rows() - 1);
      Eigen::MatrixXd dtd = d;
      dtd.topRows(d.rows() - 1) -= d.bottomRows(d.rows() - 1);
      out += mu * dtd;
    }
    return out;
  };
  const Eigen::MatrixXd e = desired.data() - best_response.data();
  const Eigen::MatrixXd b = J.apply_transpose(Eigen::MatrixXd(e * w2.asDiagonal()));
  const CgSolution cg = conjugate_gradient(normal, b, options_.cg_iterations, options_.cg_tolerance);
  if (log_) {
    char line[200];
    std::snprintf(line, sizeof line, "%d CG iterations, residual %.2g of the right-hand side, %zu secants, %s, %.2f s",
                  cg.iterations, cg.relative_residual, du.size(),
                  residual_ ? "with the residual SVR" : "no residual SVR",
                  std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    log_(line);
  }
  signal::TimeHistory next = best_drive;
  next.data() += cg.x;
  return next;
}

}  // namespace rigdrive::control
