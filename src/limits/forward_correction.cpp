#include "rigdrive/limits/forward_correction.hpp"

#include "drive_problem.hpp"

#include <memory>

namespace rigdrive::limits {

std::function<signal::TimeHistory(const signal::TimeHistory&)> forward_correction(const ForwardModel& model,
                                                                                   const signal::TimeHistory& desired,
                                                                                   DriveSolveOptions options) {
  // The desired response checked against the model once, here, with the drive solve's own
  // messages (channels, rate, NaN or Inf, a zero channel, options), before any iteration plays;
  // its weights (given, or 1 / RMS of the desired response) then stay fixed.
  options.response_weights = detail::make_problem(model, desired, options).weights;
  auto shared = std::make_shared<const ForwardModel>(model);
  return [shared, options](const signal::TimeHistory& error) { return solve_drive(*shared, error, options).drive; };
}

}  // namespace rigdrive::limits
