#pragma once
// The composite inverse model (paper: COMPOSITE MODELING, Figures 3-4): the drive for a response
// a is the linear part plus the nonlinear remainder,
//     c = Hinv * a + psi(phi_a),
// where psi is a vector-valued SVR trained on the residuals the linear part leaves,
//     D = { (phi_r(k), n(k) - (Hinv * r)(k)) }.
// Both parts and the training set live here; the strategies in strategies.hpp use them.

#include "rigdrive/control/psi_selection.hpp"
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
  // When old records are dropped, the dual of the points that stay is the next training's warm
  // start (projected back onto sum_i Gamma_i = 0); false: a cold start after every drop.
  bool warm_start_across_drops = true;
  // The kernel cache grows to the whole kernel matrix of the set (l^2 floats; 6000 points:
  // 137 MB) while that takes at most this many MB: a row evicted is a row computed again, and an
  // SMO run asks for most rows thousands of times. 0: svr.smo.cache_mb as given.
  double whole_kernel_cache_mb = 256.0;
  // The inputs' standardization fitted on the first training kept for the later ones: refitted on
  // every grown set it changes the kernel between every two old points, so the warm start is
  // optimal nowhere. Off: measured, it saved no SMO iterations (bench_svr_between_plays keep_std=1).
  bool keep_standardization = false;
  // psi's SMO tolerance (the optimality gap, on targets scaled to unit RMS), in place of
  // svr.smo.tolerance: 1e-2 takes half the SMO iterations of LIBSVM's 1e-3 and leaves a psi
  // 0.3 % RMS away from it, far below what the tube of epsilon lets it fit (docs/performance.md).
  // 0: svr.smo.tolerance as given.
  double smo_tolerance = 1e-2;
  // C and epsilon chosen by held-out error on the first training's set (D_0, before the first
  // play) and kept for the later ones; off: svr.C and svr.epsilon as given.
  PsiSelectionOptions select;
};

// The rows of a record (samples x drive channels of Hinv's residual) that enter the training set:
// `budget` rows, a share `focus` of them where the residual (each channel scaled by its RMS) is
// largest, the rest evenly spaced; sorted, no row twice.
std::vector<Eigen::Index> training_rows(const Eigen::Ref<const Eigen::MatrixXd>& residual, Eigen::Index budget, double focus);

// The growing training set of observe-adapt, with its policy for staying bounded:
// every played record contributes points_per_record evenly spaced samples; the identification
// record (D_0) keeps at most half of max_points; when the set would exceed max_points, the oldest
// iteration records are dropped whole, so the newest observations (nearest to the desired
// response) always stay. The dual solution is kept for a warm start, the dropped rows taken out.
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
  // The choice of C and epsilon, once the first training made it (options().select.enabled).
  const std::optional<PsiSelection>& selection() const { return selection_; }

 private:
  NonlinearOptions options_;
  Eigen::MatrixXd inputs_, targets_;
  std::vector<Eigen::Index> record_sizes_;  // rows per record, oldest first; record 0 may be D_0
  bool has_identification_record_ = false;
  Eigen::VectorXd target_scale_;
  Eigen::MatrixXd warm_gamma_;  // rows for the first warm_gamma_.rows() points, still valid
  std::optional<PsiSelection> selection_;
  std::optional<svr::Standardization> standardization_;  // of the first training (keep_standardization)
  svr::TrainReport report_;
  // The dropped rows [start, start + n) leave the warm start too (or all of it, if not kept).
  void drop_warm_rows(Eigen::Index start, Eigen::Index n);
};

}  // namespace rigdrive::control
