#pragma once
// The drive through the forward model, in the time domain, over the whole record:
//
//     c = argmin  sum_k || W (y(k) - a(k)) ||^2  +  lambda s || D c ||^2,     y = H * c,
//
// a the desired response, W = diag(response_weights) (default 1 / RMS(a_j), so every response
// channel counts by its relative error, the RMS error ratio's terms), D the difference operator
// of order 0 (ridge), 1 (velocity) or 2 (acceleration) along time, each drive channel alone, with
// c = 0 before the record. s = sum_i ||W H(i)||_F^2 / n is the model's mean energy gain per
// actuator, so lambda is unit-free: lambda = 1e-3 weighs a drive's differences a thousandth of
// what they would cost through an average actuator's path.
//
// The normal equations (T^T W^2 T + lambda s D^T D) c = T^T W^2 a, T the block-Toeplitz
// convolution matrix of H, are banded: unknowns ordered sample-major (c_0(1..n), c_1(1..n), ...),
// every block row couples only the K samples on either side. Built directly from sums of tap
// products (never from T), they are factored by SuiteSparse CHOLMOD with the natural ordering,
// the band's own. Where the inverse FIR struggles (more responses than actuators, ill-conditioned
// rigs) this solve is still a least-squares fit of the response itself; it also serves as the
// correction step of predict-correct: c_{i+1} = c_i + solve_drive(model, a - a~_i).

#include "rigdrive/limits/forward_model.hpp"
#include "rigdrive/signal/time_history.hpp"

#include <Eigen/Core>

#include <stdexcept>

namespace rigdrive::limits {

struct DriveSolveOptions {
  double lambda = 1e-4;        // relative weight of ||D c||^2 (see above); >= 0
  int difference_order = 1;    // D: 0, 1 or 2
  Eigen::VectorXd response_weights;  // m entries > 0, or empty for 1 / RMS(target)
  // Long records in windows of this many seconds, each starting from the drive already solved
  // (its FIR memory and differences carried over, so the stitched drive has no seam). 0: the
  // whole record in one solve.
  double window_s = 0.0;
  double overlap_s = 5.0;      // look-ahead past each window's committed part
};

struct DriveSolution {
  signal::TimeHistory drive;               // n channels, the model's drive names
  signal::TimeHistory predicted_response;  // H * drive, the model's response names
  Eigen::VectorXd predicted_error_ratio;   // RMS(a - y) / RMS(a) per response channel
  double objective = 0.0;                  // the minimized sum, weighted
  int windows = 0;
  double reciprocal_condition = 0.0;       // CHOLMOD's estimate, smallest over windows
  double seconds = 0.0;
};

// Thrown when the normal equations cannot be factored (not positive definite: lambda = 0 with a
// rig the data do not determine) or give non-finite drive samples. The message says what to change.
class DriveSolveError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Throws std::invalid_argument for a target of the wrong shape or rate, with NaN or Inf (naming
// the channel and sample), a zero target channel with default weights, or bad options; and
// DriveSolveError as above.
DriveSolution solve_drive(const ForwardModel& model, const signal::TimeHistory& target,
                          const DriveSolveOptions& options = {});

}  // namespace rigdrive::limits
