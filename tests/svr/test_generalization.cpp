// Generalization: on a known smooth nonlinear vector function with noise, the held-out error of
// the VV-SVR falls as the training set grows and beats the best linear (least-squares) fit.
#include "rigdrive/svr/train.hpp"

#include "svr_test_data.hpp"

#include <Eigen/QR>
#include <gtest/gtest.h>

namespace rigdrive::svr {
namespace {

double test_mse(const Eigen::MatrixXd& predicted, const Eigen::MatrixXd& truth) {
  return (predicted - truth).array().square().mean();
}

TEST(SvrGeneralization, ErrorFallsWithSamplesAndBeatsLinearFit) {
  const Eigen::Index d = 3, n = 3;
  const auto test = testing::make_dataset(500, n, d, 0.0, 99);  // noiseless truth
  TrainOptions o;
  o.C = 5.0;
  o.epsilon = 0.05;
  o.kernel = Kernel{KernelType::rbf, 0.3};
  double previous = 1e300;
  for (const Eigen::Index l : {50, 200, 800}) {
    const auto ds = testing::make_dataset(l, n, d, 0.2, 100 + static_cast<unsigned>(l));
    const Model m = train(ds.inputs, ds.targets, o);
    const double svr = test_mse(m.predict_rows(test.inputs), test.targets);
    // Linear least squares with intercept, solved independently by QR.
    Eigen::MatrixXd A(l, n + 1);
    A << ds.inputs, Eigen::VectorXd::Ones(l);
    const Eigen::MatrixXd W = A.colPivHouseholderQr().solve(ds.targets);
    Eigen::MatrixXd At(test.inputs.rows(), n + 1);
    At << test.inputs, Eigen::VectorXd::Ones(test.inputs.rows());
    const double linear = test_mse(At * W, test.targets);
    EXPECT_LT(svr, previous) << "l = " << l;
    EXPECT_LT(svr, 0.5 * linear) << "l = " << l << " svr " << svr << " linear " << linear;
    previous = svr;
  }
  EXPECT_LT(previous, 0.02);
}

}  // namespace
}  // namespace rigdrive::svr
