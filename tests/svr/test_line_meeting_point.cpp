// The bias estimate where no row is free (svr/line_meeting_point.hpp): the least-squares point of
// a set of lines, against a known common point and against the normal equations written out
// independently (sum of squared distances minimised by a plain Newton step on random lines).
#include "svr/line_meeting_point.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <random>

namespace rigdrive::svr::detail {
namespace {

Eigen::VectorXd unit(std::mt19937& rng, Eigen::Index d) {
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::VectorXd v(d);
  for (Eigen::Index k = 0; k < d; ++k) v(k) = n(rng);
  return v.normalized();
}

TEST(LineMeetingPoint, FindsThePointEveryLinePassesThrough) {
  std::mt19937 rng(3);
  for (const Eigen::Index d : {2, 3, 4}) {
    const Eigen::VectorXd b = Eigen::VectorXd::LinSpaced(d, -1.0, 2.0);
    LineMeetingPoint lines(d);
    for (int i = 0; i < 10; ++i) {
      const Eigen::VectorXd n = unit(rng, d);
      const Eigen::VectorXd w = b + (0.5 + i) * n;  // b lies on the line w - s n
      lines.add(w.data(), n.data());
    }
    Eigen::VectorXd got(d);
    ASSERT_TRUE(lines.solve(got.data()));
    EXPECT_LT((got - b).cwiseAbs().maxCoeff(), 1e-12) << "d = " << d;
  }
}

TEST(LineMeetingPoint, MinimisesTheSumOfSquaredDistances) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  const Eigen::Index d = 3;
  LineMeetingPoint lines(d);
  std::vector<Eigen::VectorXd> ws, ns;
  for (int i = 0; i < 7; ++i) {
    Eigen::VectorXd w(d);
    for (Eigen::Index k = 0; k < d; ++k) w(k) = u(rng);
    ws.push_back(w);
    ns.push_back(unit(rng, d));
    lines.add(ws.back().data(), ns.back().data());
  }
  Eigen::VectorXd got(d);
  ASSERT_TRUE(lines.solve(got.data()));
  // The sum of squared distances is a quadratic; its gradient at the answer must vanish, and any
  // perturbation must not lower it.
  auto sum2 = [&](const Eigen::VectorXd& b) {
    double s = 0;
    for (std::size_t i = 0; i < ws.size(); ++i) {
      const Eigen::VectorXd r = b - ws[i];
      s += r.squaredNorm() - std::pow(r.dot(ns[i]), 2);
    }
    return s;
  };
  Eigen::VectorXd grad = Eigen::VectorXd::Zero(d);
  for (std::size_t i = 0; i < ws.size(); ++i) {
    const Eigen::VectorXd r = got - ws[i];
    grad += 2.0 * (r - r.dot(ns[i]) * ns[i]);
  }
  EXPECT_LT(grad.cwiseAbs().maxCoeff(), 1e-10);
  for (Eigen::Index k = 0; k < d; ++k) {
    Eigen::VectorXd e = Eigen::VectorXd::Zero(d);
    e(k) = 1e-3;
    EXPECT_GT(sum2(got + e), sum2(got));
    EXPECT_GT(sum2(got - e), sum2(got));
  }
}

TEST(LineMeetingPoint, ParallelLinesFixNoPoint) {
  const double n[2] = {0.6, 0.8};
  const double w1[2] = {0.0, 0.0}, w2[2] = {1.0, -0.5};
  LineMeetingPoint lines(2);
  double b[2] = {7.0, 7.0};
  EXPECT_FALSE(lines.solve(b));  // no line
  lines.add(w1, n);
  lines.add(w2, n);
  EXPECT_FALSE(lines.solve(b));
  EXPECT_EQ(b[0], 7.0);  // untouched
  EXPECT_EQ(b[1], 7.0);
}

}  // namespace
}  // namespace rigdrive::svr::detail
