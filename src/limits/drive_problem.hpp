#pragma once
// The weighted drive problem and the normal equations of one window of it (drive_solve.hpp):
// shared by the CHOLMOD solve and the Ipopt solve, which see the same quadratic
//
//     f(x) = x^T P x - 2 b^T x + constant,   x the window's drive, sample-major (x[k n + a]),
//
// with everything before the window fixed: the FIR memory of earlier drive samples is taken off
// the target, and the difference rows that reach back across the window's start use the earlier
// samples as constants. Inside the library only.

#include "rigdrive/limits/drive_solve.hpp"

#include <Eigen/Core>

#include <vector>

namespace rigdrive::limits::detail {

struct DriveProblem {
  Eigen::Index n = 0, m = 0, samples = 0;
  int max_lag = 0;  // K
  int order = 1;
  double penalty = 0.0;  // lambda s
  double sample_rate = 1.0;
  std::vector<Eigen::MatrixXd> hw;  // W H(i), m x n
  Eigen::MatrixXd aw;               // W a, samples x m
  // prefix[d][J - d] = sum_{j=d}^{J} hw(j)^T hw(j - d), n x n, J = d..K: the block of P between
  // samples p and p + d is prefix[d][min(K, length - 1 - p) - d] (the record's end truncates it).
  std::vector<std::vector<Eigen::MatrixXd>> prefix;
  double target_energy = 0.0;  // ||W a||^2, the objective's natural scale
  Eigen::VectorXd weights;     // W's diagonal
};

// The objective of the whole record for `drive` (samples x n) whose response through the model
// is `predicted` (samples x m): ||W (predicted - a)||^2 + lambda s ||D drive||^2.
double record_objective(const DriveProblem& p, const Eigen::MatrixXd& drive, const Eigen::MatrixXd& predicted);

// Validates the target and options (throws std::invalid_argument) and weights the problem.
DriveProblem make_problem(const ForwardModel& model, const signal::TimeHistory& target,
                          const DriveSolveOptions& options);

struct WindowSystem {
  Eigen::Index first = 0, length = 0, n = 0;
  // Lower triangle of P in compressed columns, rows sorted: column j holds rows
  // row[col_start[j] .. col_start[j + 1]).
  std::vector<int> col_start, row;
  std::vector<double> value;
  Eigen::VectorXd rhs;  // b
  double constant = 0.0;
  Eigen::Index unknowns() const { return length * n; }
};

// The window [first, first + length): rows of `drive` (samples x n) before `first` are the fixed
// history, the rest is ignored.
WindowSystem build_window(const DriveProblem& p, Eigen::Index first, Eigen::Index length,
                          const Eigen::MatrixXd& drive);

// P x from the lower triangle.
Eigen::VectorXd multiply(const WindowSystem& s, const Eigen::VectorXd& x);
double objective(const WindowSystem& s, const Eigen::VectorXd& x);

// Sample-major vector <-> rows [first, first + length) of a samples x n matrix.
Eigen::VectorXd window_vector(const Eigen::MatrixXd& drive, Eigen::Index first, Eigen::Index length);
void store_window(const Eigen::VectorXd& x, Eigen::Index first, Eigen::Index length, Eigen::MatrixXd& drive);

// Windows of a long record: each solves [first, first + length) and keeps [first, first + keep);
// the last keeps all it solved. window = 0 or >= samples: one window.
struct Window {
  Eigen::Index first, length, keep;
};
std::vector<Window> plan_windows(Eigen::Index samples, Eigen::Index window, Eigen::Index overlap);

// Difference coefficients of order 0..2 on c(k - order .. k).
std::vector<double> difference_coefficients(int order);

}  // namespace rigdrive::limits::detail
