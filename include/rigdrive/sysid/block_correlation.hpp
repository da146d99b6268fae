#pragma once
// Lagged cross-correlations of long records in bounded memory, for the normal equations.
//
//   c_p(d) = sum_t x_p(t) y_p(t + d),   d = dlo..dhi,   x_p, y_p zero outside 0..l-1
//
// for several channel pairs p at once. One FFT of the whole record per channel would hold
// O(l) complex samples per channel; instead x is cut into segments of B samples and each is
// correlated circularly with the piece of y it can reach (B + D samples, D = dhi - dlo) in an
// FFT of N = B + D points, which cannot wrap for the lags kept. The segment spectra products are
// summed over segments in the frequency domain (the inverse FFT is linear), so only one inverse
// FFT per pair is left at the end. Memory: one N-point spectrum per pair and per channel,
// O((pairs + channels) D), whatever l; N is a few times D so the FFT work per sample stays
// close to that of one long FFT.

#include <Eigen/Core>

#include <span>
#include <vector>

namespace rigdrive::sysid {

struct CorrelationPair {
  Eigen::Index x = 0;  // index into the x columns
  Eigen::Index y = 0;  // index into the y columns
};

// x_columns and y_columns: records of equal length `length` (spans of at least that many
// samples). Returns (dhi - dlo + 1) x pairs.size(): column p holds c_p(dlo..dhi). `segment`
// forces the segment length B (tests); 0 picks N ~ 8 D. Throws std::invalid_argument for
// dlo > dhi, a bad pair index or a short column.
Eigen::MatrixXd block_correlations(const std::vector<std::span<const double>>& x_columns,
                                   const std::vector<std::span<const double>>& y_columns, Eigen::Index length,
                                   const std::vector<CorrelationPair>& pairs, Eigen::Index dlo, Eigen::Index dhi,
                                   Eigen::Index segment = 0);

}  // namespace rigdrive::sysid
