#include "rigdrive/sysid/lagged_gram.hpp"

#include "rigdrive/sysid/block_correlation.hpp"

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

namespace rigdrive::sysid {

namespace {

// sum_k x(k - i) y(k - i + d) for k = 0..l-1, i.e. sum_t x(t) y(t + d) over the t that the
// regressor's window [-i, l-1-i] keeps: the full correlation minus the samples of [0, l-1] it cuts off.
double windowed_correlation(const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>& y,
                            double full, Eigen::Index i, Eigen::Index d) {
  const Eigen::Index l = x.size();
  const Eigen::Index keep_lo = std::max<Eigen::Index>(0, -i);
  const Eigen::Index keep_hi = std::min<Eigen::Index>(l - 1, l - 1 - i);
  auto cut = [&](Eigen::Index t0, Eigen::Index t1) {
    // Only t with t + d inside the record contribute to the full correlation.
    t0 = std::max({t0, Eigen::Index{0}, -d});
    t1 = std::min({t1, l - 1, l - 1 - d});
    double s = 0.0;
    for (Eigen::Index t = t0; t <= t1; ++t) s += x[t] * y[t + d];
    return s;
  };
  if (keep_lo > keep_hi) return 0.0;  // |i| >= l: the window holds no sample at all
  return full - cut(0, keep_lo - 1) - cut(keep_hi + 1, l - 1);
}

}  // namespace

NormalEquations lagged_normal_equations(const Eigen::Ref<const Eigen::MatrixXd>& response,
                                        const Eigen::Ref<const Eigen::MatrixXd>& drive, int kmin, int kmax) {
  if (kmin > kmax) throw std::invalid_argument("normal equations: kmin above kmax");
  if (response.rows() != drive.rows()) throw std::invalid_argument("normal equations: drive and response lengths differ");
  const Eigen::Index l = response.rows(), m = response.cols(), n = drive.cols();
  const Eigen::Index r = static_cast<Eigen::Index>(kmax) - kmin + 1;

  // All full correlations in one segment-wise pass (block_correlation.hpp), memory O(m^2 r):
  // Gram pairs (a, b), a <= b, at lags -(r-1)..r-1; cross pairs (response a, drive c) at
  // kmin..kmax. y columns are the responses, then the drives.
  std::vector<std::span<const double>> x_cols, y_cols;
  for (Eigen::Index j = 0; j < m; ++j) x_cols.emplace_back(response.col(j).data(), static_cast<std::size_t>(l));
  y_cols = x_cols;
  for (Eigen::Index c = 0; c < n; ++c) y_cols.emplace_back(drive.col(c).data(), static_cast<std::size_t>(l));
  std::vector<CorrelationPair> pairs;
  for (Eigen::Index a = 0; a < m; ++a) {
    for (Eigen::Index b = a; b < m; ++b) pairs.push_back({a, b});
  }
  const Eigen::Index gram_pairs = static_cast<Eigen::Index>(pairs.size());
  for (Eigen::Index a = 0; a < m; ++a) {
    for (Eigen::Index c = 0; c < n; ++c) pairs.push_back({a, m + c});
  }
  const Eigen::Index dlo = std::min<Eigen::Index>(-(r - 1), kmin), dhi = std::max<Eigen::Index>(r - 1, kmax);
  const auto t0 = std::chrono::steady_clock::now();
  const Eigen::MatrixXd corr = block_correlations(x_cols, y_cols, l, pairs, dlo, dhi);
  const auto t1 = std::chrono::steady_clock::now();
  auto full = [&](Eigen::Index pair, Eigen::Index d) { return corr(d - dlo, pair); };
  auto at = [&](Eigen::Index ch, Eigen::Index t) { return t >= 0 && t < l ? response(t, ch) : 0.0; };

  NormalEquations ne;
  ne.kmin = kmin;
  ne.kmax = kmax;
  ne.gram.resize(m * r, m * r);
  ne.cross.resize(m * r, n);
  ne.drive_energy = drive.squaredNorm();

  // Samples entering (enter(p) = r(-1-i)) and leaving (leave(p) = r(l-1-i)) the window when the
  // lag i = kmin + p steps by one.
  Eigen::MatrixXd enter(r, m), leave(r, m);
  for (Eigen::Index j = 0; j < m; ++j) {
    for (Eigen::Index p = 0; p < r; ++p) {
      enter(p, j) = at(j, -1 - (kmin + p));
      leave(p, j) = at(j, l - 1 - (kmin + p));
    }
  }

  Eigen::Index pair = 0;
  for (Eigen::Index a = 0; a < m; ++a) {
    for (Eigen::Index b = a; b < m; ++b, ++pair) {
      auto block = ne.gram.block(a * r, b * r, r, r);
      // First row (lag i = kmin against i' = kmin + q, d = -q) and first column (the first
      // row of block (b, a), whose correlation is c_ab at the opposite lag).
      for (Eigen::Index q = 0; q < r; ++q) {
        block(0, q) = windowed_correlation(response.col(a), response.col(b), full(pair, -q), kmin, -q);
        block(q, 0) = windowed_correlation(response.col(b), response.col(a), full(pair, q), kmin, -q);
      }
      // Down the diagonals, a column at a time (contiguous in memory): column q + 1 needs only
      // column q.
      for (Eigen::Index q = 0; q + 1 < r; ++q) {
        const double eb = enter(q, b), lb = leave(q, b);
        for (Eigen::Index p = 0; p + 1 < r; ++p) {
          block(p + 1, q + 1) = block(p, q) + enter(p, a) * eb - leave(p, a) * lb;
        }
      }
      if (b != a) ne.gram.block(b * r, a * r, r, r) = block.transpose();
    }
  }
  for (Eigen::Index a = 0; a < m; ++a) {
    for (Eigen::Index c = 0; c < n; ++c) {
      const Eigen::Index cp = gram_pairs + a * n + c;
      for (Eigen::Index p = 0; p < r; ++p) ne.cross(a * r + p, c) = full(cp, kmin + p);
    }
  }
  ne.seconds_correlations = std::chrono::duration<double>(t1 - t0).count();
  ne.seconds_assembly = std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
  return ne;
}

Eigen::MatrixXd explicit_regressor(const Eigen::Ref<const Eigen::MatrixXd>& response, int kmin, int kmax) {
  if (kmin > kmax) throw std::invalid_argument("regressor: kmin above kmax");
  const Eigen::Index l = response.rows(), m = response.cols(), r = kmax - kmin + 1;
  Eigen::MatrixXd phi = Eigen::MatrixXd::Zero(l, m * r);
  for (Eigen::Index j = 0; j < m; ++j) {
    for (Eigen::Index p = 0; p < r; ++p) {
      const Eigen::Index shift = kmin + p;  // column holds r_j(k - shift)
      for (Eigen::Index k = std::max<Eigen::Index>(0, shift); k < std::min<Eigen::Index>(l, l + shift); ++k) {
        phi(k, j * r + p) = response(k - shift, j);
      }
    }
  }
  return phi;
}

}  // namespace rigdrive::sysid
