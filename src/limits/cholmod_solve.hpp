#pragma once
// One window's normal equations P x = b factored and solved by SuiteSparse CHOLMOD.

#include "drive_problem.hpp"

#include <Eigen/Core>

namespace rigdrive::limits::detail {

struct CholmodResult {
  Eigen::VectorXd x;
  double reciprocal_condition = 0.0;  // CHOLMOD's rough estimate (min/max of diag(L))^2
};

// Throws DriveSolveError when P is not positive definite, with a message naming the window and
// suggesting lambda > 0.
CholmodResult cholmod_solve(const WindowSystem& system);

}  // namespace rigdrive::limits::detail
