#pragma once
// Newton's method on the optimality conditions of the p = 2 dual, for a given active structure:
// the final phase's finish (newton_finish.hpp) where its steps only crawl (the linear kernel with d = 2, where two rows
// on their balls cannot both stay there while they turn: for d = 2 a fixed sum G_i + G_j leaves
// them two points, so every turn passes through a free row).
//
// With the rows split into bound (G_i = C n_i, ||n_i|| = 1), free (0 < ||G_i|| < C) and zero, and
// r_i = y_i - sum_j K_ij G_j - b, the optimum of that structure is where
//
//   bound:  r_i points along n_i:        T_i^T r_i = 0           (d - 1 equations, T_i spans n_i's
//                                                                  tangent space; rho_i = n_i . r_i)
//   free:   r_i = eps G_i / ||G_i||                               (d equations)
//   sum_i G_i = 0                                                 (d equations),
//
// square in (d - 1) angles per bound row, d entries per free row and b. Linearised (a bound row
// moves by C T_i xi_i, so T_i -> T_i - n_i xi_i^T; a free row by dG_i), scaled to symmetry:
//
//   bound i:  C rho_i xi_i + C T_i^T sum_j K_ij dG_j + C T_i^T beta = C T_i^T r_i
//   free i:   sum_j K_ij dG_j + eps (I - m_i m_i^T) / ||G_i|| dG_i + beta = r_i - eps m_i
//   sum:      sum_bound C T_i xi_i + sum_free dG_i = -sum_i G_i
//
// and solved densely (at most 12 iterations; it gives up when the residual stops halving). It converges quadratically where the structure is the optimum's, which
// first-order steps only approach; zero rows are left to the caller's gap to judge. Private to
// the solver.

#include <Eigen/Core>

namespace rigdrive::svr::detail {

struct SphereNewtonResult {
  bool converged = false;
  int iterations = 0;
  double residual = 0;  // the largest equation residual, in the units of r
};

// K: m x m kernel of the rows taken part (the first `bound` of them on their balls, the rest
// free); Y: m x d targets; G: m x d (in: the start, out: the solution); b: d (in/out). Stops when
// the largest residual is below `tol`. Fails (converged = false; G and b then unspecified) when
// the iteration stalls or leaves the structure: a bound row's residual inside the tube (rho_i <
// eps), a free row at zero or beyond its ball.
SphereNewtonResult solve_on_spheres(const Eigen::MatrixXd& K, const Eigen::MatrixXd& Y, double C, double epsilon,
                                    Eigen::Index bound, Eigen::MatrixXd& G, Eigen::VectorXd& b, double tol);

}  // namespace rigdrive::svr::detail
