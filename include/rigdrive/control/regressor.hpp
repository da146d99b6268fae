#pragma once
// The regressor of the nonlinear part: phi_a(k) stacks a_j(k + lag) for every response channel
// j and every lag of the window, zero outside the record (the paper's padding). The linear part
// uses the full kmin..kmax window; the nonlinear part gets its own short, strided one (the curse
// of dimensionality, paper Fig. 8): e.g. lags -8..8 step 2 on 2 channels is 18 inputs, not 1602.

#include <Eigen/Core>

#include <string>
#include <vector>

namespace rigdrive::control {

struct RegressorWindow {
  int first_lag = -8;
  int last_lag = 8;
  int stride = 2;
  std::vector<int> lags() const;       // first, first + stride, ..., <= last
  Eigen::Index inputs(Eigen::Index response_channels) const { return response_channels * static_cast<Eigen::Index>(lags().size()); }
  std::string describe() const;
};

void validate(const RegressorWindow& w);

// Rows k = 0..L-1 of phi (L x m*lags): column j*lags + t is response(k + lag_t, j).
Eigen::MatrixXd build_regressors(const Eigen::Ref<const Eigen::MatrixXd>& response, const RegressorWindow& window);
// Only the rows listed.
Eigen::MatrixXd build_regressors(const Eigen::Ref<const Eigen::MatrixXd>& response, const RegressorWindow& window,
                                 const std::vector<Eigen::Index>& rows);

}  // namespace rigdrive::control
