#pragma once
// The composite inverse model (paper: COMPOSITE MODELING, Figures 3-4): the drive for a response
// a is the linear part plus the nonlinear remainder,
//     c = Hinv * a + psi(phi_a),
// where psi is a vector-valued SVR trained on the residuals the linear part leaves,
//     D = { (phi_r(k), n(k) - (Hinv * r)(k)) }.
// Both parts and the training set live here; the strategies in strategies.hpp use them.

#include "rigdrive/control/regressor.hpp"
#include "rigdrive/signal/time_history.hpp"
#include "rigdrive/svr/model.hpp"
#include "rigdrive/svr/train.hpp"
#include "rigdrive/sysid/inverse_fir.hpp"

#include <functional>
#include <optional>
#include <string>

namespace rigdrive::control {

struct NonlinearPart {
  svr::Model model;              // trained on targets divided by target_scale
  RegressorWindow window;
  Eigen::VectorXd target_scale;  // per drive channel
  // psi(phi_a(k)) for every k: samples x drive channels, in drive units.
  Eigen::MatrixXd predict(const Eigen::Ref<const Eigen::MatrixXd>& response) const;
  // sum_t d psi / d a(k + lag_t) * e(k + lag_t): the nonlinear part's linearization at a,
  // applied to e (samples x drive channels). What predict-correct needs.
  Eigen::MatrixXd linearized(const Eigen::Ref<const Eigen::MatrixXd>& response, const Eigen::Ref<const Eigen::MatrixXd>& error) const;
};

class CompositeInverse {
 public:
  explicit CompositeInverse(sysid::InverseFir linear) : linear_(std::move(linear)) {}
  const sysid::InverseFir& linear() const { return linear_; }
  const std::optional<NonlinearPart>& nonlinear() const { return nonlinear_; }
  void set_nonlinear(NonlinearPart part) { nonlinear_ = std::move(part); }

  // c = Hinv * a + psi(phi_a) (the linear part alone while psi is not trained).
  signal::TimeHistory drive_for(const signal::TimeHistory& response) const;
  // The Jacobian of drive_for at a applied to e: Hinv * e + d psi/d phi * phi_e.
  signal::TimeHistory linearized_correction(const signal::TimeHistory& response, const signal::TimeHistory& error) const;

 private:
  sysid::InverseFir linear_;
  std::optional<NonlinearPart> nonlinear_;
};

struct NonlinearOptions {
  RegressorWindow window;
  svr::TrainOptions svr;              // C, epsilon, kernel, loss norm, SMO tolerance and cache
  Eigen::Index points_per_record = 1500;  // observations taken from one played record (evenly spaced)
  Eigen::Index max_points = 6000;         // bound on the training set: training time stays bounded
  // Share of a record's points taken where the linear part's residual is largest, the rest evenly
  // spaced: the nonlinearity shows in short events (a tire leaving its pad, a bump stop), which
  // evenly spaced points mostly miss. 0: evenly spaced only.
  double residual_focus = 0.0;
};

// The rows of a record (samples x drive channels of Hinv's residual) that enter the training set:
// `budget` rows, a share `focus` of them where the residual (each channel scaled by its RMS) is
// largest, the rest evenly spaced; sorted, no row twice.
std::vector<Eigen::Index> training_rows(const Eigen::Ref<const Eigen::MatrixXd>& residual, Eigen::Index budget, double focus);

// The growing training set of observe-adapt, with its policy for staying bounded:
// every played record contributes points_per_record evenly spaced samples; the identification
// record (D_0) keeps at most half of max_points; when the set would exceed max_points, the oldest
// iteration records are dropped whole, so the newest observations (nearest to the desired
// response) always stay. The dual solution is kept for a warm start as long as nothing is dropped.
class TrainingSet {
 public:
  explicit TrainingSet(NonlinearOptions options);
  // Adds (phi_r(k), c(k) - (Hinv * r)(k)) for the sampled k of one record.
  void add_record(const sysid::InverseFir& linear, const signal::TimeHistory& drive, const signal::TimeHistory& response,
                  bool identification_record);
  // Trains psi on the current set (warm start when possible) and returns it.
  NonlinearPart train(std::function<void(const std::string&)> log = {});
  Eigen::Index size() const { return inputs_.rows(); }
  const svr::TrainReport& last_report() const { return report_; }
  const NonlinearOptions& options() const { return options_; }

 private:
  NonlinearOptions options_;
  Eigen::MatrixXd inputs_, targets_;
  std::vector<Eigen::Index> record_sizes_;  // rows per record, oldest first; record 0 may be D_0
  bool has_identification_record_ = false;
  Eigen::VectorXd target_scale_;
  Eigen::MatrixXd warm_gamma_;  // rows for the first warm_gamma_.rows() points, still valid
  svr::TrainReport report_;
};

}  // namespace rigdrive::control
