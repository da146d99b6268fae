#include "rigdrive/control/strategies.hpp"

#include <stdexcept>
#include <string>

namespace rigdrive::control {

PredictCorrect::PredictCorrect(const CompositeInverse& model, Eigen::VectorXd weights, InverseFn linear_correction,
                               std::string label)
    : model_(model), weights_(std::move(weights)), linear_correction_(std::move(linear_correction)), label_(std::move(label)) {}

signal::TimeHistory PredictCorrect::first_drive(const signal::TimeHistory& desired) { return model_.drive_for(desired); }

signal::TimeHistory PredictCorrect::propose(const signal::TimeHistory& desired, const signal::TimeHistory& best_drive,
                                            const signal::TimeHistory& best_response) {
  signal::TimeHistory error = desired;
  error.data() -= best_response.data();
  // Linearized at the desired response: where the drive is headed, not where it is now.
  signal::TimeHistory correction;
  if (linear_correction_) {
    correction = linear_correction_(error);
    if (correction.channels() != best_drive.channels() || correction.samples() != best_drive.samples()) {
      throw std::runtime_error(label_ + ": the linear correction has " + std::to_string(correction.channels()) + " x " +
                               std::to_string(correction.samples()) + " samples, the drive " +
                               std::to_string(best_drive.channels()) + " x " + std::to_string(best_drive.samples()));
    }
    if (model_.nonlinear()) correction.data() += model_.nonlinear()->linearized(desired.data(), error.data());
  } else {
    correction = model_.linearized_correction(desired, error);
  }
  signal::TimeHistory next = best_drive;
  if (weights_.size() == 0) {
    next.data() += correction.data();
  } else {
    if (weights_.size() != next.channels()) throw std::invalid_argument("predict-correct: one weight per drive channel");
    next.data() += correction.data() * weights_.asDiagonal();
  }
  return next;
}

ObserveAdapt::ObserveAdapt(CompositeInverse model, TrainingSet training, Log log, AdaptUpdate update)
    : model_(std::move(model)), training_(std::move(training)), log_(std::move(log)), update_(update) {}

signal::TimeHistory ObserveAdapt::first_drive(const signal::TimeHistory& desired) { return model_.drive_for(desired); }

void ObserveAdapt::observe(const signal::TimeHistory& drive, const signal::TimeHistory& response) {
  training_.add_record(model_.linear(), drive, response, false);
  model_.set_nonlinear(training_.train(log_));
}

signal::TimeHistory ObserveAdapt::propose(const signal::TimeHistory& desired, const signal::TimeHistory& best_drive,
                                          const signal::TimeHistory& best_response) {
  signal::TimeHistory next = model_.drive_for(desired);
  if (update_ == AdaptUpdate::model_difference) {
    next.data() += best_drive.data() - model_.drive_for(best_response).data();
  }
  return next;
}

}  // namespace rigdrive::control
