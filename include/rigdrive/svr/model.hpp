#pragma once
// A trained vector-valued SVR: psi(x) = sum_i Gamma_i k(z_i, s(x)) + b, with Gamma_i, b in R^d
// and s(x) = (x - mean) ./ scale the input standardization learnt from the training set. The
// standardization belongs to the model so that callers always pass inputs in their own units.

#include "rigdrive/svr/kernel.hpp"
#include "rigdrive/svr/norm.hpp"

#include <Eigen/Core>

namespace rigdrive::svr {

// Per-input affine scaling. scale is never zero: a constant input gets scale 1.
struct Standardization {
  Eigen::VectorXd mean;   // n_inputs
  Eigen::VectorXd scale;  // n_inputs, > 0

  static Standardization identity(Eigen::Index n_inputs);
  // Mean and (population) standard deviation of each column of samples x inputs.
  static Standardization fit(const Eigen::Ref<const Eigen::MatrixXd>& inputs);
  Eigen::MatrixXd apply(const Eigen::Ref<const Eigen::MatrixXd>& inputs) const;
};

struct Model {
  Kernel kernel;                    // resolved (gamma fixed)
  LossNorm loss_norm = LossNorm::two;
  double C = 1.0;                   // the training parameters, kept for the record
  double epsilon = 0.1;
  Standardization standardization;
  Eigen::MatrixXd support_vectors;  // n_sv x n_inputs, standardized
  Eigen::MatrixXd coefficients;     // n_sv x d: Gamma_i
  Eigen::VectorXd bias;             // d

  Eigen::Index n_inputs() const { return support_vectors.cols(); }
  Eigen::Index n_outputs() const { return bias.size(); }
  Eigen::Index n_support_vectors() const { return support_vectors.rows(); }

  // psi(x) for one input vector (n_inputs) in the caller's units.
  Eigen::VectorXd predict(const Eigen::Ref<const Eigen::VectorXd>& x) const;
  // Rows of inputs (samples x n_inputs) -> samples x d.
  Eigen::MatrixXd predict_rows(const Eigen::Ref<const Eigen::MatrixXd>& inputs) const;
  // Jacobian d psi / d x (d x n_inputs) at x, in the caller's units (chain rule through s).
  Eigen::MatrixXd gradient(const Eigen::Ref<const Eigen::VectorXd>& x) const;
};

}  // namespace rigdrive::svr
