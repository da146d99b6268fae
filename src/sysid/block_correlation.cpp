#include "rigdrive/sysid/block_correlation.hpp"

#include <unsupported/Eigen/FFT>

#include <algorithm>
#include <complex>
#include <stdexcept>
#include <string>

namespace rigdrive::sysid {

namespace {

// Smallest n' >= n that is a multiple of 4 with prime factors 2, 3, 5 only: KISS FFT takes its
// fast real-input path only for lengths divisible by 4.
Eigen::Index fast_real_fft_size(Eigen::Index n) {
  for (Eigen::Index m = std::max<Eigen::Index>(n, 4);; ++m) {
    if (m % 4 != 0) continue;
    Eigen::Index r = m;
    for (Eigen::Index p : {2, 3, 5}) {
      while (r % p == 0) r /= p;
    }
    if (r == 1) return m;
  }
}

// Which columns of a set some pair uses: the others need no spectrum.
std::vector<bool> used(std::size_t columns, const std::vector<CorrelationPair>& pairs, bool x_side) {
  std::vector<bool> u(columns, false);
  for (const auto& p : pairs) u[static_cast<std::size_t>(x_side ? p.x : p.y)] = true;
  return u;
}

}  // namespace

Eigen::MatrixXd block_correlations(const std::vector<std::span<const double>>& x_columns,
                                   const std::vector<std::span<const double>>& y_columns, Eigen::Index length,
                                   const std::vector<CorrelationPair>& pairs, Eigen::Index dlo, Eigen::Index dhi,
                                   Eigen::Index segment) {
  if (dlo > dhi) throw std::invalid_argument("block correlations: lowest lag above highest lag");
  if (length < 0 || segment < 0) throw std::invalid_argument("block correlations: negative length or segment");
  auto check = [&](const std::vector<std::span<const double>>& cols, const char* what) {
    for (std::size_t c = 0; c < cols.size(); ++c) {
      if (static_cast<Eigen::Index>(cols[c].size()) < length) {
        throw std::invalid_argument(std::string("block correlations: ") + what + " column " + std::to_string(c) +
                                    " holds " + std::to_string(cols[c].size()) + " samples, expected " +
                                    std::to_string(length));
      }
    }
  };
  check(x_columns, "x");
  check(y_columns, "y");
  for (std::size_t p = 0; p < pairs.size(); ++p) {
    if (pairs[p].x < 0 || pairs[p].x >= static_cast<Eigen::Index>(x_columns.size()) || pairs[p].y < 0 ||
        pairs[p].y >= static_cast<Eigen::Index>(y_columns.size())) {
      throw std::invalid_argument("block correlations: pair " + std::to_string(p) + " names a missing column");
    }
  }

  const Eigen::Index lags = dhi - dlo + 1, span_d = dhi - dlo;
  const Eigen::Index npairs = static_cast<Eigen::Index>(pairs.size());
  Eigen::MatrixXd out = Eigen::MatrixXd::Zero(lags, npairs);
  if (length == 0 || npairs == 0) return out;

  // N ~ 8 D keeps the overhead of the segment overlap (N / B) near 8/7; a record shorter than
  // that is one segment.
  Eigen::Index nfft = 0, b = 0;
  if (segment > 0) {
    b = segment;
    nfft = b + span_d;
  } else {
    nfft = std::min(fast_real_fft_size(std::max<Eigen::Index>(8 * lags, 256)), fast_real_fft_size(length + span_d));
    b = nfft - span_d;
  }
  const Eigen::Index bins = nfft / 2 + 1;

  const std::vector<bool> x_used = used(x_columns.size(), pairs, true);
  const std::vector<bool> y_used = used(y_columns.size(), pairs, false);
  Eigen::ArrayXXcd x_spec(bins, static_cast<Eigen::Index>(x_columns.size()));
  Eigen::ArrayXXcd y_spec(bins, static_cast<Eigen::Index>(y_columns.size()));
  Eigen::ArrayXXcd sum = Eigen::ArrayXXcd::Zero(bins, npairs);
  std::vector<double> buffer(static_cast<std::size_t>(nfft));
  Eigen::FFT<double> fft;  // keeps its plan for nfft across the segments
  fft.SetFlag(Eigen::FFT<double>::HalfSpectrum);

  for (Eigen::Index s = 0; s < length; s += b) {
    const Eigen::Index x_end = std::min(s + b, length);
    for (std::size_t c = 0; c < x_columns.size(); ++c) {
      if (!x_used[c]) continue;
      std::fill(buffer.begin(), buffer.end(), 0.0);
      std::copy(x_columns[c].begin() + s, x_columns[c].begin() + x_end, buffer.begin());
      fft.fwd(&x_spec(0, static_cast<Eigen::Index>(c)), buffer.data(), nfft);
    }
    // y(s + dlo + u), u = 0..N-1: what x(s..s+B-1) meets at lags dlo..dhi.
    const Eigen::Index y_begin = std::max<Eigen::Index>(s + dlo, 0);
    const Eigen::Index y_end = std::min<Eigen::Index>(s + dlo + nfft, length);
    for (std::size_t c = 0; c < y_columns.size(); ++c) {
      if (!y_used[c]) continue;
      std::fill(buffer.begin(), buffer.end(), 0.0);
      if (y_begin < y_end) {
        std::copy(y_columns[c].begin() + y_begin, y_columns[c].begin() + y_end,
                  buffer.begin() + (y_begin - (s + dlo)));
      }
      fft.fwd(&y_spec(0, static_cast<Eigen::Index>(c)), buffer.data(), nfft);
    }
    for (Eigen::Index p = 0; p < npairs; ++p) {
      const auto& pr = pairs[static_cast<std::size_t>(p)];
      sum.col(p) += x_spec.col(pr.x).conjugate() * y_spec.col(pr.y);
    }
  }

  for (Eigen::Index p = 0; p < npairs; ++p) {
    const Eigen::VectorXcd spectrum = sum.col(p).matrix();
    fft.inv(buffer.data(), spectrum.data(), nfft);  // scaled by 1/N
    for (Eigen::Index d = 0; d < lags; ++d) out(d, p) = buffer[static_cast<std::size_t>(d)];
  }
  return out;
}

}  // namespace rigdrive::sysid
