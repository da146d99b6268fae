#pragma once
// Identification of the linear inverse model from a noise run: drive N (l x n) played, response
// R (l x m) recorded. Solves regularized least squares (paper eq. 17, with Phi_r^T on the right)
//
//     (G + gamma Q0m) H^T = Phi^T N,     G = Phi^T Phi,  Q0m = I_m kron Q0,
//
// the n drive channels sharing one Cholesky factorization of size m r. Before that every drive
// and response channel is divided by its RMS over the training part, so gamma weighs the same
// whatever the units (on the paper's trailer, in cm with RMS near 1 cm, the normalized problem
// is nearly the paper's own, and its gamma = 1 keeps its meaning). gamma is NOT divided by l:
// doubling the record halves the regularization's relative pull, as in eq. (17).

#include "rigdrive/signal/time_history.hpp"
#include "rigdrive/sysid/inverse_fir.hpp"
#include "rigdrive/sysid/lagged_gram.hpp"
#include "rigdrive/sysid/regularizer.hpp"

#include <Eigen/Core>

#include <stdexcept>
#include <string>

namespace rigdrive::sysid {

struct IdentifyOptions {
  int kmin = -100;
  int kmax = 100;
  Regularizer regularizer;  // kind None: plain least squares, eq. (13)
  double gamma = 0.0;       // >= 0, on the normalized problem; ignored when auto_gamma
  bool auto_gamma = false;  // choose gamma by generalized cross-validation (gcv.hpp)
  // The last fraction of the record is held out: the model is fitted on the first part and its
  // fit reported on both. 0 fits on everything.
  double holdout_fraction = 0.0;
};

struct FitReport {
  Eigen::Index train_samples = 0;
  Eigen::Index holdout_samples = 0;
  // Mean squared error of the predicted drive Hinv * r against the played drive, per drive
  // channel, in drive unit^2 (the paper's "average mean squared error" is their mean).
  Eigen::VectorXd train_mse;
  Eigen::VectorXd holdout_mse;  // empty without a held-out part
  Eigen::VectorXd train_error_ratio;    // RMS(error) / RMS(drive), per drive channel
  Eigen::VectorXd holdout_error_ratio;
  double gamma = 0.0;
  bool gamma_from_gcv = false;
  double gcv_score = 0.0;            // when gamma_from_gcv
  double effective_parameters = 0.0; // tr((G + gamma Q)^-1 G) per drive channel, when gamma_from_gcv
  double reciprocal_condition = 0.0; // 1-norm estimate (LLT or dpocon) for the factored (normalized) matrix
  std::string regularizer;           // describe() of the regularizer
  double seconds_normal_equations = 0.0;
  double seconds_solve = 0.0;
};

struct Identification {
  InverseFir model;
  FitReport fit;
};

// Thrown when the normal equations cannot be solved: the message says why and suggests a
// regularizer or a larger gamma.
class SingularSystemError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Validates everything (same length and rate, finite samples, no all-zero channel, enough samples
// for m r taps, sane parameters) before any computation; throws std::invalid_argument naming
// the channel, sample or parameter, or SingularSystemError.
Identification identify_inverse_fir(const signal::TimeHistory& drive, const signal::TimeHistory& response,
                                    const IdentifyOptions& options);

// Solves (G + gamma I_m kron Q0) X = cross for X ((m r) x n) by one Cholesky factorization.
// Throws SingularSystemError when the factorization fails or its reciprocal condition estimate
// is below ~ 100 eps. `rcond` receives the estimate.
Eigen::MatrixXd solve_regularized(const NormalEquations& ne, const Eigen::MatrixXd& lag_penalty_q0, double gamma,
                                  double* rcond = nullptr);

// Q0m = I_m kron Q0, the penalty over all of one drive channel's unknowns.
Eigen::MatrixXd block_penalty(const Eigen::MatrixXd& lag_penalty_q0, Eigen::Index responses);

}  // namespace rigdrive::sysid
