// The lag search finds a shift put in by hand, either way, on several channels, and says where
// the records overlap.
#include "rigdrive/signal/alignment.hpp"

#include <gtest/gtest.h>

#include <random>

using namespace rigdrive::signal;

namespace {
Eigen::MatrixXd noise(Eigen::Index rows, Eigen::Index cols, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g;
  Eigen::MatrixXd x(rows, cols);
  for (Eigen::Index i = 0; i < x.size(); ++i) x(i) = g(rng);
  return x;
}
}  // namespace

TEST(Alignment, FindsAKnownShiftEitherWay) {
  const Eigen::MatrixXd base = noise(3000, 2, 7);
  const Eigen::MatrixXd desired = base.middleRows(100, 2000);
  for (const Eigen::Index shift : {Eigen::Index{0}, Eigen::Index{37}, Eigen::Index{-55}}) {
    // achieved(k + shift) = desired(k), plus a little noise and an offset.
    const Eigen::MatrixXd achieved =
        (base.middleRows(100 - shift, 2100).array() + 0.1 * noise(2100, 2, 8).array() + 3.0).matrix();
    const Alignment a = align(desired, achieved, 100);
    EXPECT_EQ(a.lag, shift);
    EXPECT_GT(a.correlation, 0.9);
    EXPECT_EQ(a.desired_first, shift < 0 ? -shift : 0);
    EXPECT_EQ(a.achieved_first, shift > 0 ? shift : 0);
    EXPECT_EQ(a.samples, std::min<Eigen::Index>(2000 - a.desired_first, 2100 - a.achieved_first));
    EXPECT_LT((desired.middleRows(a.desired_first, a.samples).array() -
               (achieved.middleRows(a.achieved_first, a.samples).array() - 3.0)).abs().maxCoeff(), 0.6);
  }
  // A window too narrow for the shift finds no shift of the right size.
  const Eigen::MatrixXd late = base.middleRows(100 - 37, 2000);
  EXPECT_NE(align(desired, late, 10).lag, 37);
  EXPECT_EQ(align(desired, late, 0).lag, 0);
}

TEST(Alignment, BadInputSaysWhat) {
  EXPECT_THROW(align(Eigen::MatrixXd::Zero(10, 2), Eigen::MatrixXd::Zero(10, 1), 3), std::invalid_argument);
  EXPECT_THROW(align(Eigen::MatrixXd::Zero(0, 1), Eigen::MatrixXd::Zero(10, 1), 3), std::invalid_argument);
  EXPECT_THROW(align(Eigen::MatrixXd::Zero(10, 1), Eigen::MatrixXd::Zero(10, 1), -1), std::invalid_argument);
}
