#include "rigdrive/control/regressor.hpp"

#include <numeric>
#include <stdexcept>

namespace rigdrive::control {

std::vector<int> RegressorWindow::lags() const {
  std::vector<int> out;
  for (int lag = first_lag; lag <= last_lag; lag += stride) out.push_back(lag);
  return out;
}

std::string RegressorWindow::describe() const {
  return "lags " + std::to_string(first_lag) + ".." + std::to_string(last_lag) + " step " + std::to_string(stride);
}

void validate(const RegressorWindow& w) {
  if (w.stride < 1) throw std::invalid_argument("regressor window: stride must be >= 1");
  if (w.last_lag < w.first_lag) throw std::invalid_argument("regressor window: last lag below first lag");
  if (w.last_lag - w.first_lag > 100000) throw std::invalid_argument("regressor window: wider than 100000 lags");
}

Eigen::MatrixXd build_regressors(const Eigen::Ref<const Eigen::MatrixXd>& response, const RegressorWindow& window,
                                 const std::vector<Eigen::Index>& rows) {
  validate(window);
  const std::vector<int> lags = window.lags();
  const auto nl = static_cast<Eigen::Index>(lags.size());
  const Eigen::Index L = response.rows();
  Eigen::MatrixXd phi(static_cast<Eigen::Index>(rows.size()), response.cols() * nl);
  for (std::size_t r = 0; r < rows.size(); ++r) {
    const Eigen::Index k = rows[r];
    for (Eigen::Index j = 0; j < response.cols(); ++j) {
      for (Eigen::Index t = 0; t < nl; ++t) {
        const Eigen::Index i = k + lags[static_cast<std::size_t>(t)];
        phi(static_cast<Eigen::Index>(r), j * nl + t) = (i >= 0 && i < L) ? response(i, j) : 0.0;
      }
    }
  }
  return phi;
}

Eigen::MatrixXd build_regressors(const Eigen::Ref<const Eigen::MatrixXd>& response, const RegressorWindow& window) {
  std::vector<Eigen::Index> rows(static_cast<std::size_t>(response.rows()));
  std::iota(rows.begin(), rows.end(), Eigen::Index{0});
  return build_regressors(response, window, rows);
}

}  // namespace rigdrive::control
