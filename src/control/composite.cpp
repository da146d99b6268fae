#include "rigdrive/control/composite.hpp"

#include "rigdrive/svr/norm.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <stdexcept>

namespace rigdrive::control {

std::vector<Eigen::Index> training_rows(const Eigen::Ref<const Eigen::MatrixXd>& residual, Eigen::Index budget, double focus) {
  const Eigen::Index samples = residual.rows();
  const auto focused = static_cast<Eigen::Index>(std::llround(std::clamp(focus, 0.0, 1.0) * static_cast<double>(budget)));
  const Eigen::Index even = budget - focused;
  std::vector<char> taken(static_cast<std::size_t>(samples), 0);
  std::vector<Eigen::Index> rows;
  for (Eigen::Index t = 0; t < even; ++t) {
    const Eigen::Index k = (t * samples) / even + (samples / even) / 2;
    rows.push_back(k);
    taken[static_cast<std::size_t>(k)] = 1;
  }
  if (focused > 0) {
    // The largest residuals, each channel scaled by its RMS so that no channel's unit decides.
    const Eigen::RowVectorXd scale = (residual.colwise().squaredNorm() / static_cast<double>(samples)).cwiseSqrt().cwiseMax(1e-300);
    const Eigen::VectorXd size = (residual.array().rowwise() / scale.array()).matrix().rowwise().squaredNorm();
    std::vector<Eigen::Index> order(static_cast<std::size_t>(samples));
    std::iota(order.begin(), order.end(), Eigen::Index{0});
    std::stable_sort(order.begin(), order.end(), [&](Eigen::Index a, Eigen::Index b) { return size[a] > size[b]; });
    for (Eigen::Index k : order) {
      if (static_cast<Eigen::Index>(rows.size()) == budget) break;
      if (!taken[static_cast<std::size_t>(k)]) rows.push_back(k);
    }
    std::sort(rows.begin(), rows.end());
  }
  return rows;
}

Eigen::MatrixXd NonlinearPart::predict(const Eigen::Ref<const Eigen::MatrixXd>& response) const {
  // Row blocks bound the regressor matrix's memory for long records.
  const Eigen::Index L = response.rows(), block = 4096;
  Eigen::MatrixXd out(L, target_scale.size());
  for (Eigen::Index k0 = 0; k0 < L; k0 += block) {
    const Eigen::Index n = std::min(block, L - k0);
    std::vector<Eigen::Index> rows(static_cast<std::size_t>(n));
    std::iota(rows.begin(), rows.end(), k0);
    out.middleRows(k0, n) = model.predict_rows(build_regressors(response, window, rows)) * target_scale.asDiagonal();
  }
  return out;
}

Eigen::MatrixXd NonlinearPart::linearized(const Eigen::Ref<const Eigen::MatrixXd>& response,
                                          const Eigen::Ref<const Eigen::MatrixXd>& error) const {
  const Eigen::Index L = response.rows();
  Eigen::MatrixXd out(L, target_scale.size());
  for (Eigen::Index k = 0; k < L; ++k) {
    const std::vector<Eigen::Index> row{k};
    const Eigen::VectorXd phi_a = build_regressors(response, window, row).row(0).transpose();
    const Eigen::VectorXd phi_e = build_regressors(error, window, row).row(0).transpose();
    out.row(k) = (target_scale.asDiagonal() * (model.gradient(phi_a) * phi_e)).transpose();
  }
  return out;
}

signal::TimeHistory CompositeInverse::drive_for(const signal::TimeHistory& response) const {
  signal::TimeHistory drive = linear_.apply(response);
  if (nonlinear_) drive.data() += nonlinear_->predict(response.data());
  return drive;
}

signal::TimeHistory CompositeInverse::linearized_correction(const signal::TimeHistory& response,
                                                            const signal::TimeHistory& error) const {
  signal::TimeHistory correction = linear_.apply(error);
  if (nonlinear_) correction.data() += nonlinear_->linearized(response.data(), error.data());
  return correction;
}

namespace {

// The dual rows of dropped points leave the others' sum off zero. Subtracting the mean of the
// nonzero rows from each of them is the least change that restores it and leaves the zero rows
// zero (the Euclidean projection onto sum_i Gamma_i = 0 with them fixed): a zero row made
// slightly nonzero points in an arbitrary direction, and the SMO then crawls to take each back.
// Rows pushed past the ball ||Gamma_i||_q <= C go back onto it and the rest is spread again over
// the rows inside. False when a few passes cannot place it (the caller starts cold).
bool project_to_zero_sum(Eigen::MatrixXd& gamma, double C, svr::LossNorm norm) {
  const Eigen::Index l = gamma.rows(), d = gamma.cols();
  std::vector<char> on_ball(static_cast<std::size_t>(l), 0);  // or zero: fixed
  for (Eigen::Index i = 0; i < l; ++i) on_ball[static_cast<std::size_t>(i)] = gamma.row(i).isZero(0.0) ? 1 : 0;
  for (int pass = 0; pass < 8; ++pass) {
    const Eigen::RowVectorXd sum = gamma.colwise().sum();
    if (sum.cwiseAbs().maxCoeff() <= 1e-12 * C * static_cast<double>(l)) return true;
    const auto free = static_cast<Eigen::Index>(std::count(on_ball.begin(), on_ball.end(), 0));
    if (free == 0) return false;
    const Eigen::RowVectorXd shift = sum / static_cast<double>(free);
    for (Eigen::Index i = 0; i < l; ++i) {
      if (on_ball[static_cast<std::size_t>(i)]) continue;
      gamma.row(i) -= shift;
      const Eigen::RowVectorXd row = gamma.row(i);
      const double q = svr::dual_norm(row.data(), d, norm);
      if (q >= C) {
        gamma.row(i) *= C / q;
        on_ball[static_cast<std::size_t>(i)] = 1;
      }
    }
  }
  return gamma.colwise().sum().cwiseAbs().maxCoeff() <= 1e-9 * C * static_cast<double>(l);
}

}  // namespace

TrainingSet::TrainingSet(NonlinearOptions options) : options_(std::move(options)) {
  validate(options_.window);
  if (options_.points_per_record < 10 || options_.max_points < 2 * options_.points_per_record) {
    throw std::invalid_argument("nonlinear training: need points_per_record >= 10 and max_points >= 2 x points_per_record");
  }
}

void TrainingSet::add_record(const sysid::InverseFir& linear, const signal::TimeHistory& drive,
                             const signal::TimeHistory& response, bool identification_record) {
  if (drive.samples() != response.samples()) throw std::invalid_argument("nonlinear training: drive and response lengths differ");
  const Eigen::MatrixXd residual = drive.data() - linear.apply(response.data());
  // D_0 gets half the bound; each iteration record points_per_record (<= max_points / 2).
  Eigen::Index budget = identification_record ? options_.max_points / 2 : options_.points_per_record;
  budget = std::min(budget, response.samples());
  const std::vector<Eigen::Index> rows = training_rows(residual, budget, options_.residual_focus);
  const Eigen::MatrixXd phi = build_regressors(response.data(), options_.window, rows);
  Eigen::MatrixXd d(phi.rows(), residual.cols());
  for (std::size_t r = 0; r < rows.size(); ++r) d.row(static_cast<Eigen::Index>(r)) = residual.row(rows[r]);

  if (target_scale_.size() == 0) {  // the first record fixes the scale: RMS of its residual per channel
    target_scale_ = (d.colwise().squaredNorm() / static_cast<double>(d.rows())).cwiseSqrt().transpose();
    for (Eigen::Index c = 0; c < target_scale_.size(); ++c) {
      if (!(target_scale_[c] > 0.0)) target_scale_[c] = 1.0;
    }
  }
  // Drop the oldest iteration records (never D_0) until the new one fits.
  while (inputs_.rows() + phi.rows() > options_.max_points) {
    const std::size_t victim = has_identification_record_ ? 1 : 0;
    if (victim >= record_sizes_.size()) break;
    const Eigen::Index start = std::accumulate(record_sizes_.begin(), record_sizes_.begin() + static_cast<std::ptrdiff_t>(victim), Eigen::Index{0});
    const Eigen::Index n = record_sizes_[victim];
    const Eigen::Index tail = inputs_.rows() - start - n;
    inputs_.middleRows(start, tail) = inputs_.bottomRows(tail).eval();
    targets_.middleRows(start, tail) = targets_.bottomRows(tail).eval();
    inputs_.conservativeResize(inputs_.rows() - n, Eigen::NoChange);
    targets_.conservativeResize(targets_.rows() - n, Eigen::NoChange);
    record_sizes_.erase(record_sizes_.begin() + static_cast<std::ptrdiff_t>(victim));
    drop_warm_rows(start, n);
  }
  const Eigen::Index old = inputs_.rows();
  inputs_.conservativeResize(old + phi.rows(), phi.cols());
  targets_.conservativeResize(old + d.rows(), d.cols());
  inputs_.bottomRows(phi.rows()) = phi;
  targets_.bottomRows(d.rows()) = d * target_scale_.cwiseInverse().asDiagonal();
  record_sizes_.push_back(phi.rows());
  if (identification_record && record_sizes_.size() == 1) has_identification_record_ = true;
}

void TrainingSet::drop_warm_rows(Eigen::Index start, Eigen::Index n) {
  if (!options_.warm_start_across_drops) {
    warm_gamma_.resize(0, 0);
    return;
  }
  const Eigen::Index kept = warm_gamma_.rows();
  if (kept <= start) return;  // the dual covers only rows before the dropped ones
  if (kept < start + n) {
    warm_gamma_.conservativeResize(start, Eigen::NoChange);
    return;
  }
  const Eigen::Index tail = kept - start - n;
  warm_gamma_.middleRows(start, tail) = warm_gamma_.bottomRows(tail).eval();
  warm_gamma_.conservativeResize(kept - n, Eigen::NoChange);
}

NonlinearPart TrainingSet::train(std::function<void(const std::string&)> log) {
  if (inputs_.rows() == 0) throw std::logic_error("nonlinear training: the training set is empty");
  if (options_.select.enabled && !selection_) {
    selection_ = select_psi_parameters(inputs_, targets_, options_.svr, options_.select);
    options_.svr.C = selection_->C;
    options_.svr.epsilon = selection_->epsilon;
    warm_gamma_.resize(0, 0);  // a dual for another C need not be feasible
    if (log) log(selection_->describe());
  }
  svr::TrainOptions opt = options_.svr;
  if (options_.smo_tolerance > 0) opt.smo.tolerance = options_.smo_tolerance;
  const double whole_mb = static_cast<double>(inputs_.rows()) * static_cast<double>(inputs_.rows()) * sizeof(float) / (1024.0 * 1024.0);
  if (whole_mb <= options_.whole_kernel_cache_mb) opt.smo.cache_mb = std::max(opt.smo.cache_mb, whole_mb + 1.0);
  if (warm_gamma_.rows() > 0 && warm_gamma_.cols() == targets_.cols()) {
    // New points start at Gamma = 0; after a drop the rest no longer sum to zero.
    Eigen::MatrixXd warm = Eigen::MatrixXd::Zero(inputs_.rows(), targets_.cols());
    warm.topRows(warm_gamma_.rows()) = warm_gamma_;
    if (project_to_zero_sum(warm, opt.C, opt.loss_norm)) opt.smo.initial_gamma = std::move(warm);
  }
  NonlinearPart part;
  part.window = options_.window;
  part.target_scale = target_scale_;
  if (options_.keep_standardization && opt.standardize) {
    if (!standardization_) standardization_ = svr::Standardization::fit(inputs_);
    opt.standardize = false;
    part.model = svr::train(standardization_->apply(inputs_), targets_, opt, &report_);
    part.model.standardization = *standardization_;
  } else {
    part.model = svr::train(inputs_, targets_, opt, &report_);
  }
  warm_gamma_ = report_.gamma;
  if (log) {
    char line[200];
    std::snprintf(line, sizeof line,
                  "SVR on %lld points x %lld inputs: %lld support vectors, %lld iterations, %lld kernel rows, %.2f s%s",
                  static_cast<long long>(inputs_.rows()), static_cast<long long>(inputs_.cols()),
                  static_cast<long long>(report_.support_vectors), static_cast<long long>(report_.iterations),
                  static_cast<long long>(report_.kernel_rows), report_.seconds,
                  opt.smo.initial_gamma.size() ? " (warm start)" : "");
    log(line);
  }
  return part;
}

}  // namespace rigdrive::control
