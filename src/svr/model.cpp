#include "rigdrive/svr/model.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace rigdrive::svr {

Standardization Standardization::identity(Eigen::Index n_inputs) {
  return {Eigen::VectorXd::Zero(n_inputs), Eigen::VectorXd::Ones(n_inputs)};
}

Standardization Standardization::fit(const Eigen::Ref<const Eigen::MatrixXd>& inputs) {
  if (inputs.rows() == 0) throw std::invalid_argument("standardization: no samples");
  Standardization s;
  s.mean = inputs.colwise().mean().transpose();
  s.scale.resize(inputs.cols());
  for (Eigen::Index c = 0; c < inputs.cols(); ++c) {
    const double sd = std::sqrt((inputs.col(c).array() - s.mean(c)).square().mean());
    // A constant input carries no information; scale 1 keeps it harmless instead of dividing by 0.
    s.scale(c) = sd > 1e-12 * (1.0 + std::abs(s.mean(c))) ? sd : 1.0;
  }
  return s;
}

Eigen::MatrixXd Standardization::apply(const Eigen::Ref<const Eigen::MatrixXd>& inputs) const {
  if (inputs.cols() != mean.size())
    throw std::invalid_argument("standardization: inputs have " + std::to_string(inputs.cols()) +
                                " columns, the model expects " + std::to_string(mean.size()));
  return (inputs.rowwise() - mean.transpose()).array().rowwise() / scale.transpose().array();
}

Eigen::VectorXd Model::predict(const Eigen::Ref<const Eigen::VectorXd>& x) const {
  if (x.size() != n_inputs())
    throw std::invalid_argument("svr predict: input has " + std::to_string(x.size()) +
                                " entries, the model expects " + std::to_string(n_inputs()));
  const Eigen::VectorXd z = (x - standardization.mean).cwiseQuotient(standardization.scale);
  Eigen::VectorXd y = bias;
  for (Eigen::Index i = 0; i < n_support_vectors(); ++i) {
    const Eigen::VectorXd sv = support_vectors.row(i).transpose();
    y += kernel(sv.data(), z.data(), z.size()) * coefficients.row(i).transpose();
  }
  return y;
}

Eigen::MatrixXd Model::predict_rows(const Eigen::Ref<const Eigen::MatrixXd>& inputs) const {
  Eigen::MatrixXd out(inputs.rows(), n_outputs());
  for (Eigen::Index r = 0; r < inputs.rows(); ++r) out.row(r) = predict(inputs.row(r).transpose()).transpose();
  return out;
}

Eigen::MatrixXd Model::gradient(const Eigen::Ref<const Eigen::VectorXd>& x) const {
  if (x.size() != n_inputs())
    throw std::invalid_argument("svr gradient: input has " + std::to_string(x.size()) +
                                " entries, the model expects " + std::to_string(n_inputs()));
  const Eigen::Index n = n_inputs();
  const Eigen::VectorXd z = (x - standardization.mean).cwiseQuotient(standardization.scale);
  Eigen::MatrixXd jac = Eigen::MatrixXd::Zero(n_outputs(), n);
  Eigen::VectorXd dk(n);
  for (Eigen::Index i = 0; i < n_support_vectors(); ++i) {
    const Eigen::VectorXd sv = support_vectors.row(i).transpose();
    dk.setZero();
    kernel.add_gradient_in_x(sv.data(), z.data(), n, 1.0, dk.data());
    jac += coefficients.row(i).transpose() * dk.transpose();
  }
  // dz/dx = diag(1 / scale)
  return jac * standardization.scale.cwiseInverse().asDiagonal();
}

}  // namespace rigdrive::svr
