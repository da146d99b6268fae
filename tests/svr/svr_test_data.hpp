#pragma once
// Shared synthetic data of the SVR tests: a smooth nonlinear vector function of the inputs plus
// uniform noise, reproducible from a seed.
#include <Eigen/Core>

#include <cmath>
#include <random>

namespace rigdrive::svr::testing {

struct Dataset {
  Eigen::MatrixXd inputs;   // l x n
  Eigen::MatrixXd targets;  // l x d
};

// f_k(x) = sin(x_0 + k/2) + 0.5 x_1 x_{2 mod n} cos(k) + 0.3 x_{k mod n}^2, inputs uniform in [-2, 2].
inline Eigen::VectorXd smooth_function(const Eigen::VectorXd& x, Eigen::Index d) {
  const Eigen::Index n = x.size();
  Eigen::VectorXd y(d);
  for (Eigen::Index k = 0; k < d; ++k) {
    const double kk = static_cast<double>(k);
    y(k) = std::sin(x(0) + 0.5 * kk) + 0.5 * x(1 % n) * x(2 % n) * std::cos(kk) + 0.3 * x(k % n) * x(k % n);
  }
  return y;
}

inline Dataset make_dataset(Eigen::Index l, Eigen::Index n, Eigen::Index d, double noise, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> in(-2.0, 2.0), e(-noise, noise);
  Dataset ds{Eigen::MatrixXd(l, n), Eigen::MatrixXd(l, d)};
  for (Eigen::Index i = 0; i < l; ++i) {
    for (Eigen::Index k = 0; k < n; ++k) ds.inputs(i, k) = in(rng);
    const Eigen::VectorXd x = ds.inputs.row(i).transpose();
    ds.targets.row(i) = smooth_function(x, d).transpose();
    for (Eigen::Index k = 0; k < d; ++k) ds.targets(i, k) += e(rng);
  }
  return ds;
}

}  // namespace rigdrive::svr::testing
