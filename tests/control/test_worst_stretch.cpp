// worst_stretch (control/worst_stretch.hpp): an error burst in an otherwise small error is found
// where it was put, with the share of the error energy it holds; bad input is refused by name.

#include "rigdrive/control/worst_stretch.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>
#include <vector>

using namespace rigdrive;
using signal::TimeHistory;

namespace {

constexpr double kRate = 100.0;

TimeHistory history(Eigen::MatrixXd x) {
  std::vector<signal::ChannelInfo> ch(static_cast<std::size_t>(x.cols()), {"CH", "m"});
  return TimeHistory(std::move(ch), kRate, std::move(x));
}

}  // namespace

TEST(WorstStretch, FindsTheBurstAndTheShareOfTheErrorItHolds) {
  const Eigen::Index n = 1000;
  Eigen::MatrixXd desired(n, 2), response(n, 2);
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 1.0);
  for (Eigen::Index t = 0; t < n; ++t) {
    desired(t, 0) = std::sin(2 * std::numbers::pi * 1.3 * static_cast<double>(t) / kRate);
    desired(t, 1) = 10.0 * std::cos(2 * std::numbers::pi * 0.7 * static_cast<double>(t) / kRate);  // another scale
    response.row(t) = desired.row(t);
    response(t, 0) += 0.01 * noise(rng);
    response(t, 1) += 0.1 * noise(rng);
  }
  // A burst on channel 1 in [6.0, 6.5) s, in that channel's own scale.
  for (Eigen::Index t = 600; t < 650; ++t) response(t, 1) += 5.0 * noise(rng);
  const control::ErrorStretch s = control::worst_stretch(history(desired), history(response), 0.2, 0.1);
  // Smoothed over 0.2 s, the stretch is the burst widened by at most 0.1 s either side.
  EXPECT_GE(s.first, 590);
  EXPECT_LE(s.first, 605);
  EXPECT_GE(s.last, 645);
  EXPECT_LE(s.last, 661);
  // The burst's energy against the rest, computed here directly.
  const double n_rows = static_cast<double>(n);
  const Eigen::Vector2d scale(std::sqrt(n_rows) / desired.col(0).norm(), std::sqrt(n_rows) / desired.col(1).norm());
  const Eigen::MatrixXd e = (desired - response) * scale.asDiagonal();
  const double held = e.middleRows(s.first, s.last - s.first).squaredNorm() / e.squaredNorm();
  EXPECT_NEAR(s.share, held, 1e-12);
  EXPECT_GT(s.share, 0.9);
}

TEST(WorstStretch, RefusesMismatchedRecordsAndBadOptions) {
  const TimeHistory a = history(Eigen::MatrixXd::Ones(100, 2)), b = history(Eigen::MatrixXd::Zero(90, 2));
  EXPECT_THROW((void)control::worst_stretch(a, b, 0.2, 0.1), std::invalid_argument);
  EXPECT_THROW((void)control::worst_stretch(a, a, 0.0, 0.1), std::invalid_argument);
  EXPECT_THROW((void)control::worst_stretch(a, a, 0.2, 1.0), std::invalid_argument);
  EXPECT_THROW((void)control::worst_stretch(a, a, 0.2, 0.0), std::invalid_argument);
}

TEST(WorstStretch, SeveralStretchesComeInTimeOrderApartByTheGapWorstFirstFound) {
  const Eigen::Index n = 1500;
  Eigen::MatrixXd desired(n, 1), response(n, 1);
  for (Eigen::Index t = 0; t < n; ++t) desired(t, 0) = response(t, 0) = std::sin(2 * std::numbers::pi * 0.9 * static_cast<double>(t) / kRate);
  // Three bursts: the largest late, a middle one early, a small one between them.
  for (Eigen::Index t = 1100; t < 1150; ++t) response(t, 0) += 3.0;
  for (Eigen::Index t = 200; t < 250; ++t) response(t, 0) += 2.0;
  for (Eigen::Index t = 700; t < 720; ++t) response(t, 0) += 0.5;
  const TimeHistory a = history(desired), y = history(response);
  const std::vector<control::ErrorStretch> s = control::worst_stretches(a, y, 0.2, 0.1, 3, 1.0);
  ASSERT_EQ(s.size(), 3u);
  EXPECT_LT(s[0].first, 250);
  EXPECT_GT(s[1].first, 600);
  EXPECT_LT(s[1].last, 800);
  EXPECT_GT(s[2].first, 1000);
  for (std::size_t i = 0; i + 1 < s.size(); ++i) EXPECT_GE(s[i + 1].first - s[i].last, 100) << "at least the gap apart";
  EXPECT_GT(s[2].share, s[0].share);
  EXPECT_GT(s[0].share, s[1].share);
  // One stretch is the worst one, the late burst.
  const control::ErrorStretch one = control::worst_stretch(a, y, 0.2, 0.1);
  EXPECT_EQ(one.first, s[2].first);
  EXPECT_EQ(one.last, s[2].last);
  // Two: the late one and the early one, in time order.
  const auto two = control::worst_stretches(a, y, 0.2, 0.1, 2, 1.0);
  ASSERT_EQ(two.size(), 2u);
  EXPECT_EQ(two[0].first, s[0].first);
  EXPECT_EQ(two[1].first, s[2].first);
  EXPECT_THROW((void)control::worst_stretches(a, y, 0.2, 0.1, 0, 1.0), std::invalid_argument);
  EXPECT_THROW((void)control::worst_stretches(a, y, 0.2, 0.1, 2, -1.0), std::invalid_argument);
}
