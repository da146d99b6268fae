// Segment-wise lagged correlations against the direct double sum of their definition, for
// segment lengths from one sample to the whole record and lag ranges on either side of zero.

#include "plants.hpp"

#include "rigdrive/sysid/block_correlation.hpp"

#include <gtest/gtest.h>

#include <span>
#include <vector>

using namespace rigdrive::sysid;
using rigdrive::sysid::testing::white_noise;

namespace {

std::vector<std::span<const double>> columns(const Eigen::MatrixXd& m) {
  std::vector<std::span<const double>> c;
  for (Eigen::Index j = 0; j < m.cols(); ++j) c.emplace_back(m.col(j).data(), static_cast<std::size_t>(m.rows()));
  return c;
}

// sum_t x(t) y(t + d) with both zero outside the record, straight from the definition.
double direct(const Eigen::VectorXd& x, const Eigen::VectorXd& y, Eigen::Index d) {
  double s = 0.0;
  for (Eigen::Index t = 0; t < x.size(); ++t) {
    if (t + d >= 0 && t + d < y.size()) s += x[t] * y[t + d];
  }
  return s;
}

struct Case {
  Eigen::Index length, dlo, dhi, segment;
};

}  // namespace

class BlockCorrelations : public ::testing::TestWithParam<Case> {};

TEST_P(BlockCorrelations, EqualTheDirectSum) {
  const Case c = GetParam();
  const Eigen::MatrixXd x = white_noise(c.length, 3, 31);
  const Eigen::MatrixXd y = white_noise(c.length, 2, 32) * 40.0;
  // Every x with every y, one pair twice, one column of y unused by some pairs.
  const std::vector<CorrelationPair> pairs{{0, 0}, {1, 0}, {2, 1}, {0, 1}, {2, 1}};
  const Eigen::MatrixXd got = block_correlations(columns(x), columns(y), c.length, pairs, c.dlo, c.dhi, c.segment);
  ASSERT_EQ(got.rows(), c.dhi - c.dlo + 1);
  ASSERT_EQ(got.cols(), 5);
  double scale = 0.0, worst = 0.0;
  for (std::size_t p = 0; p < pairs.size(); ++p) {
    for (Eigen::Index d = c.dlo; d <= c.dhi; ++d) {
      const double want = direct(x.col(pairs[p].x), y.col(pairs[p].y), d);
      scale = std::max(scale, std::abs(want));
      worst = std::max(worst, std::abs(got(d - c.dlo, static_cast<Eigen::Index>(p)) - want));
    }
  }
  EXPECT_LT(worst, 1e-12 * scale) << "length " << c.length << " lags " << c.dlo << ".." << c.dhi << " segment "
                                  << c.segment;
}

INSTANTIATE_TEST_SUITE_P(
    Segments, BlockCorrelations,
    ::testing::Values(Case{500, -20, 20, 0},     // one segment (auto)
                      Case{500, -20, 20, 1},     // one sample per segment
                      Case{500, -20, 20, 37},    // last segment partial
                      Case{500, -20, 20, 100},   // segments end exactly at the record's end
                      Case{3000, -60, 45, 0},    // auto, several segments
                      Case{400, 5, 30, 23},      // positive lags only
                      Case{400, -30, -5, 23},    // negative lags only
                      Case{60, -90, 80, 7},      // lags beyond the record: zeros
                      Case{1, 0, 0, 0}));

TEST(BlockCorrelations, EmptyRecordAndBadArguments) {
  const Eigen::MatrixXd x = white_noise(10, 1, 1);
  const auto cx = columns(x);
  EXPECT_TRUE(block_correlations(cx, cx, 0, {{0, 0}}, -3, 3).isZero());
  EXPECT_THROW(block_correlations(cx, cx, 10, {{0, 0}}, 3, -3), std::invalid_argument);
  EXPECT_THROW(block_correlations(cx, cx, 10, {{0, 1}}, -3, 3), std::invalid_argument);
  EXPECT_THROW(block_correlations(cx, cx, 11, {{0, 0}}, -3, 3), std::invalid_argument);  // columns too short
}
