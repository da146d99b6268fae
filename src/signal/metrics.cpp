#include "rigdrive/signal/metrics.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace rigdrive::signal {

namespace {
void check_same_shape(const Eigen::Ref<const Eigen::MatrixXd>& a, const Eigen::Ref<const Eigen::MatrixXd>& b,
                      const char* what) {
  if (a.rows() != b.rows() || a.cols() != b.cols()) {
    throw std::invalid_argument(std::string(what) + ": shapes differ (" + std::to_string(a.rows()) + "x" +
                                std::to_string(a.cols()) + " vs " + std::to_string(b.rows()) + "x" +
                                std::to_string(b.cols()) + ")");
  }
}
}  // namespace

Eigen::VectorXd rms(const Eigen::Ref<const Eigen::MatrixXd>& x) {
  if (x.rows() == 0) return Eigen::VectorXd::Zero(x.cols());
  return (x.colwise().squaredNorm() / static_cast<double>(x.rows())).cwiseSqrt().transpose();
}

Eigen::VectorXd rms(const TimeHistory& th) { return rms(th.data()); }

Eigen::VectorXd mean_squared_error(const Eigen::Ref<const Eigen::MatrixXd>& a,
                                   const Eigen::Ref<const Eigen::MatrixXd>& b) {
  check_same_shape(a, b, "mean squared error");
  if (a.rows() == 0) return Eigen::VectorXd::Zero(a.cols());
  return ((a - b).colwise().squaredNorm() / static_cast<double>(a.rows())).transpose();
}

Eigen::VectorXd rms_error_ratio(const Eigen::Ref<const Eigen::MatrixXd>& desired,
                                const Eigen::Ref<const Eigen::MatrixXd>& achieved) {
  check_same_shape(desired, achieved, "RMS error ratio");
  const Eigen::VectorXd err = rms(desired - achieved);
  const Eigen::VectorXd ref = rms(desired);
  Eigen::VectorXd m(err.size());
  for (Eigen::Index i = 0; i < m.size(); ++i) {
    if (ref[i] > 0.0) {
      m[i] = err[i] / ref[i];
    } else {
      m[i] = err[i] > 0.0 ? std::numeric_limits<double>::infinity() : 0.0;
    }
  }
  return m;
}

Eigen::VectorXd rms_error_ratio(const TimeHistory& desired, const TimeHistory& achieved) {
  return rms_error_ratio(desired.data(), achieved.data());
}

}  // namespace rigdrive::signal
