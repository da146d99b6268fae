#include "rigdrive/control/composite.hpp"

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
    warm_gamma_.resize(0, 0);  // rows moved: the old dual no longer lines up
  }
  const Eigen::Index old = inputs_.rows();
  inputs_.conservativeResize(old + phi.rows(), phi.cols());
  targets_.conservativeResize(old + d.rows(), d.cols());
  inputs_.bottomRows(phi.rows()) = phi;
  targets_.bottomRows(d.rows()) = d * target_scale_.cwiseInverse().asDiagonal();
  record_sizes_.push_back(phi.rows());
  if (identification_record && record_sizes_.size() == 1) has_identification_record_ = true;
}

NonlinearPart TrainingSet::train(std::function<void(const std::string&)> log) {
  if (inputs_.rows() == 0) throw std::logic_error("nonlinear training: the training set is empty");
  svr::TrainOptions opt = options_.svr;
  if (warm_gamma_.rows() > 0 && warm_gamma_.cols() == targets_.cols()) {
    // New points start at Gamma = 0: the sum stays zero and every norm bound holds.
    Eigen::MatrixXd warm = Eigen::MatrixXd::Zero(inputs_.rows(), targets_.cols());
    warm.topRows(warm_gamma_.rows()) = warm_gamma_;
    opt.smo.initial_gamma = std::move(warm);
  }
  NonlinearPart part;
  part.window = options_.window;
  part.target_scale = target_scale_;
  part.model = svr::train(inputs_, targets_, opt, &report_);
  warm_gamma_ = report_.gamma;
  if (log) {
    char line[200];
    std::snprintf(line, sizeof line, "SVR on %lld points x %lld inputs: %lld support vectors, %lld iterations, %.2f s%s",
                  static_cast<long long>(inputs_.rows()), static_cast<long long>(inputs_.cols()),
                  static_cast<long long>(report_.support_vectors), static_cast<long long>(report_.iterations),
                  report_.seconds, opt.smo.initial_gamma.size() ? " (warm start)" : "");
    log(line);
  }
  return part;
}

}  // namespace rigdrive::control
