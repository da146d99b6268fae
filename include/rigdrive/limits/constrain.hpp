#pragma once
// The best drive the actuators can play: the drive problem of drive_solve.hpp,
//
//     minimize  ||W (H * c - a)||^2 + lambda s ||D c||^2
//     subject to, per actuator and sample,
//       stroke_min <= c(k) <= stroke_max,
//       |c(k) - c(k-1)| fs <= max_velocity,                 k = 1..L-1
//       |c(k+1) - 2 c(k) + c(k-1)| fs^2 <= max_acceleration,  k = 1..L-2
//
// (the daemon's own checks, rig/drive_check.hpp), solved by Ipopt with exact sparse
// derivatives: the Hessian is the constant banded normal matrix, the constraints are linear with
// a constant Jacobian of 2 and 3 entries a row. Long records go in overlapping windows; each
// window starts from the drive already committed (FIR memory taken off the target, difference
// and limit rows across the seam on the committed samples), so the stitched drive has no seam and
// every limit holds across it.
//
// The limits are tightened by `margin` inside the solver so that the interior point's last
// digits cannot put a sample over the exact limit; the result is checked against the exact
// limits before it is returned.

#include "rigdrive/limits/actuator_limits.hpp"
#include "rigdrive/limits/drive_solve.hpp"

#include <stdexcept>
#include <string>
#include <vector>

namespace rigdrive::limits {

struct ConstrainOptions {
  DriveSolveOptions solve;  // lambda, D, weights; its window_s/overlap_s are for the unconstrained solve
  double window_s = 30.0;   // Ipopt window; 0: the whole record in one window
  double overlap_s = 5.0;   // look-ahead past each window's committed part
  double margin = 1e-3;     // relative tightening of every limit inside the solver
  double tolerance = 1e-8;  // Ipopt's tol on the objective normalized by ||W a||^2
  int max_iterations = 500; // per window
  // When the unconstrained drive already respects every limit it is the answer, and Ipopt is not
  // run. false: run Ipopt anyway (tests, benchmarks).
  bool skip_when_feasible = true;
};

struct ConstrainedDrive {
  signal::TimeHistory drive;
  signal::TimeHistory predicted_response;
  Eigen::VectorXd predicted_error_ratio;  // per response channel, through the forward model
  double objective = 0.0;
  DriveSolution unconstrained;  // the CHOLMOD drive it started from
  bool optimizer_ran = false;   // false: the unconstrained drive was already within the limits
  int windows = 0;
  int iterations = 0;           // Ipopt iterations, summed over windows
  double seconds = 0.0;         // Ipopt alone
  std::vector<LimitUse> use;    // of the returned drive
};

// Why the constrained solve gave no drive. The unconstrained drive is always kept in it.
class LimitsError : public std::runtime_error {
 public:
  enum class Kind { infeasible, not_converged, not_finite };
  LimitsError(Kind kind, const std::string& message, DriveSolution unconstrained)
      : std::runtime_error(message), kind_(kind), unconstrained_(std::move(unconstrained)) {}
  Kind kind() const { return kind_; }
  const DriveSolution& unconstrained() const { return unconstrained_; }

 private:
  Kind kind_;
  DriveSolution unconstrained_;
};

// `limits` in the model's drive-channel order (limits_for_drive maps a rig's). Throws
// std::invalid_argument for bad target, options or limits (validate_limits: a hold position
// outside the stroke is reported as infeasible limits there), DriveSolveError when even the
// unconstrained solve fails, and LimitsError (unconstrained result inside) when Ipopt reports
// the window infeasible, does not converge, returns non-finite samples, or a limit is exceeded.
ConstrainedDrive constrain_drive(const ForwardModel& model, const signal::TimeHistory& target,
                                 const std::vector<ActuatorLimits>& limits, const ConstrainOptions& options = {});

}  // namespace rigdrive::limits
