#pragma once
// The composite strategies of THE CONTROL SCHEME, beside the linear one in iteration.hpp.
//
// Predict-correct: the correction goes through the Jacobian of the composite inverse at the
//   desired response, c_{i+1} = c_i + w o (Hinv * e_i + d psi/d phi (phi_a) phi_e_i).
//   Its linear part may be given instead (`linear_correction`): for non-square and
//   ill-conditioned rigs, where Hinv * e is a poor drive change, the forward-model solve
//   dc = argmin ||W (H * dc - e)||^2 + lambda s ||D dc||^2 (limits/forward_correction.hpp) takes
//   its place, and the nonlinear term is added when psi is trained. The first drive is the
//   composite model's either way (Hinv * a + psi(phi_a)), so the two differ only in the step.
// Observe-adapt (the paper's 8-step algorithm): Hinv stays fixed; after every play the
//   deviation from the linear model, d_i = c_i - Hinv * a~_i, is observed at phi_{a~_i} and added
//   to the training set (D_{i+1} = D_i + new observations, bounded as TrainingSet says), psi is
//   retrained with a warm start, and the next drive is c_{i+1} = Hinv * a + psi(phi_a).
//   Past the paper, the difference update: c_{i+1} = c_i + F(a) - F(a~_i), F = Hinv * . + psi,
//   the drive moved by what the adapted model says separates the achieved response from the
//   desired one. The paper's update trusts F's absolute value, so whatever psi cannot represent
//   (its short window, its epsilon tube) stays in the drive as a fixed error; the difference
//   update only needs F's slope between a~_i and a to be right, and F(a~_i) is fitted on the
//   very play it is evaluated at, so its bias cancels and the iteration keeps converging.

#include "rigdrive/control/composite.hpp"
#include "rigdrive/control/iteration.hpp"

#include <functional>
#include <string>

namespace rigdrive::control {

using Log = std::function<void(const std::string&)>;

class PredictCorrect : public Strategy {
 public:
  // `linear_correction` empty: Hinv * e, the composite inverse's own linear part. `label` is the
  // strategy's name in tables and logs.
  PredictCorrect(const CompositeInverse& model, Eigen::VectorXd weights = {}, InverseFn linear_correction = {},
                 std::string label = "predict-correct");
  std::string name() const override { return label_; }
  signal::TimeHistory first_drive(const signal::TimeHistory& desired) override;
  signal::TimeHistory propose(const signal::TimeHistory& desired, const signal::TimeHistory& best_drive,
                              const signal::TimeHistory& best_response) override;

 private:
  const CompositeInverse& model_;
  Eigen::VectorXd weights_;
  InverseFn linear_correction_;
  std::string label_;
};

enum class AdaptUpdate {
  model_drive,       // the paper: c_{i+1} = Hinv * a + psi(phi_a)
  model_difference,  // c_{i+1} = c_i + F(a) - F(a~_i)
};

class ObserveAdapt : public Strategy {
 public:
  // `model` holds Hinv and psi_0 trained on `training` (D_0); both are copied and adapted here.
  ObserveAdapt(CompositeInverse model, TrainingSet training, Log log = {},
               AdaptUpdate update = AdaptUpdate::model_drive);
  std::string name() const override {
    return update_ == AdaptUpdate::model_drive ? "observe-adapt" : "observe-adapt-diff";
  }
  signal::TimeHistory first_drive(const signal::TimeHistory& desired) override;
  void observe(const signal::TimeHistory& drive, const signal::TimeHistory& response) override;
  signal::TimeHistory propose(const signal::TimeHistory& desired, const signal::TimeHistory& best_drive,
                              const signal::TimeHistory& best_response) override;
  const CompositeInverse& model() const { return model_; }
  const TrainingSet& training() const { return training_; }

 private:
  CompositeInverse model_;
  TrainingSet training_;
  Log log_;
  AdaptUpdate update_;
};

}  // namespace rigdrive::control
