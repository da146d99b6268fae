#pragma once
// One window of the constrained drive (constrain.hpp) as an Ipopt problem: variables the
// window's drive samples (sample-major), stroke as variable bounds, velocity and acceleration as
// linear rows whose terms on committed samples before the window are moved into the row bounds.

#include "drive_problem.hpp"

#include "rigdrive/limits/actuator_limits.hpp"

#include <Eigen/Core>

#include <string>
#include <vector>

namespace rigdrive::limits::detail {

// Per-sample limits of one actuator in drive units (already tightened by the margin).
struct SampleLimits {
  double lower = 0.0, upper = 0.0;  // stroke
  double step = 0.0;                // max |c(k) - c(k-1)|
  double curvature = 0.0;           // max |c(k+1) - 2 c(k) + c(k-1)|
};
std::vector<SampleLimits> sample_limits(const std::vector<ActuatorLimits>& limits, double sample_rate, double margin);

struct LinearRow {
  int count = 0;
  int var[3] = {0, 0, 0};
  double coef[3] = {0, 0, 0};
  double lower = 0.0, upper = 0.0;
  enum class Limit : unsigned char { velocity, acceleration } limit = Limit::velocity;
  int actuator = 0;
  Eigen::Index sample = 0;  // global sample the row is about (velocity: k; acceleration: centre k)
};

// The rows of the window [first, first + length) of a record of `samples`, with `drive` holding
// the committed samples before `first`.
std::vector<LinearRow> limit_rows(const std::vector<SampleLimits>& limits, Eigen::Index samples, Eigen::Index first,
                                  Eigen::Index length, const Eigen::MatrixXd& drive);

struct IpoptWindowResult {
  Eigen::VectorXd x;
  int status = 0;         // Ipopt::ApplicationReturnStatus
  bool solved = false;    // Solve_Succeeded or Solved_To_Acceptable_Level
  bool infeasible = false;
  int iterations = 0;
  // Multipliers at the solution (Ipopt's sign convention: grad f + J^T lambda - z_L + z_U = 0).
  Eigen::VectorXd row_multipliers, lower_bound_multipliers, upper_bound_multipliers;
  std::string status_text;
};

struct IpoptSettings {
  double tolerance = 1e-8;
  int max_iterations = 500;
  double objective_scale = 1.0;  // f is divided by this
};

// `start` (unknowns long) is the first guess; it need not be feasible.
IpoptWindowResult ipopt_solve_window(const WindowSystem& system, const std::vector<SampleLimits>& limits,
                                     const std::vector<LinearRow>& rows, const Eigen::VectorXd& start,
                                     const IpoptSettings& settings);

}  // namespace rigdrive::limits::detail
