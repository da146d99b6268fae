#pragma once
// Predict-correct's correction through the forward model (control/strategies.hpp): the linear
// part of the correction for a response error e is the drive solve of drive_solve.hpp,
//
//     dc = argmin ||W (H * dc - e)||^2 + lambda s ||D dc||^2,
//
// instead of Hinv * e. Hinv is fitted to predict the drive from the response; on a rig with more
// responses than actuators, or a nearly collinear pair of actuators, Hinv * e is not the drive
// change that best reduces e, and iteration with it settles where Hinv * e = 0, not where the
// response error is least. The forward solve is a least-squares fit of the response itself, so
// the iteration's fixed point is the drive whose response error (weighted by W) is least.
//
// W is fixed for the whole iteration: 1 / RMS of the DESIRED response per channel, so every
// channel's correction counts by its share of m_i, however small its error has become (weights
// from the error itself would chase a channel already within tau as hard as one far off).

#include "rigdrive/limits/drive_solve.hpp"
#include "rigdrive/limits/forward_model.hpp"
#include "rigdrive/signal/time_history.hpp"

#include <functional>

namespace rigdrive::limits {

// The correction e -> dc as a function (control::InverseFn's signature). `options.response_weights`
// empty: 1 / RMS(desired) per channel. The model is copied into the function. Throws
// std::invalid_argument when `desired` does not fit the model (channels, rate, NaN or Inf) or a
// desired channel is zero throughout with default weights; the function itself throws what
// solve_drive throws.
std::function<signal::TimeHistory(const signal::TimeHistory&)> forward_correction(
    const ForwardModel& model, const signal::TimeHistory& desired, DriveSolveOptions options = {});

}  // namespace rigdrive::limits
