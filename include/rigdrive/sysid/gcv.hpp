#pragma once
// Automatic choice of gamma by generalized cross-validation (Golub, Heath, Wahba 1979):
//
//   V(gamma) = (RSS(gamma) / (n l)) / (1 - df(gamma) / l)^2,   df = tr((G + gamma Q)^-1 G),
//
// the n drive channels sharing one influence matrix, so one df. Why GCV and not the marginal
// likelihood of the Bayesian reading (the "kernel" identification of Pillonetto and Ljung): the
// band preference Q_theta is only semi-definite (in-band impulse responses cost ~nothing), an
// improper prior whose likelihood needs its null space handled apart; GCV needs neither a proper
// prior nor a noise variance, and is unchanged by the scaling of Q.
//
// One generalized eigendecomposition G v = mu (G + s Q) v (s = tr G / tr Q; G + s Q is positive
// definite whenever the regularized problem is solvable at all) turns RSS and df into sums over
// eigenvalues, so each gamma costs O(m r n): a 121-point log grid over gamma/s in 1e-10..1e2
// followed by a golden-section refinement. The decomposition is O((m r)^3), a few times one
// Cholesky factorization.

#include "rigdrive/sysid/lagged_gram.hpp"

#include <Eigen/Core>

namespace rigdrive::sysid {

struct GcvChoice {
  double gamma = 0.0;
  double score = 0.0;                 // V(gamma) at the choice
  double effective_parameters = 0.0;  // df(gamma)
  Eigen::VectorXd grid_gamma;         // the scanned grid and its scores, for plots
  Eigen::VectorXd grid_score;
};

// ne: normal equations of the (normalized) problem; q: the full (m r) x (m r) penalty;
// samples: l, the number of regressor rows.
GcvChoice choose_gamma_gcv(const NormalEquations& ne, const Eigen::MatrixXd& q, Eigen::Index samples);

}  // namespace rigdrive::sysid
