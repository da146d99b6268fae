#include "rigdrive/sysid/lagged_gram.hpp"

#include "rigdrive/signal/fft.hpp"

#include <algorithm>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <vector>

namespace rigdrive::sysid {

namespace {

// Full correlation c(d) = sum_t x(t) y(t + d) of two zero-padded records, read from the
// circular correlation of their spectra (nfft long enough that the lags used do not wrap).
class Correlation {
 public:
  Correlation(const Eigen::VectorXcd& x_spec, const Eigen::VectorXcd& y_spec, Eigen::Index nfft)
      : nfft_(nfft), c_(signal::irfft((x_spec.conjugate().array() * y_spec.array()).matrix(), nfft)) {}
  double operator()(Eigen::Index d) const { return c_[d >= 0 ? d : d + nfft_]; }

 private:
  Eigen::Index nfft_;
  Eigen::VectorXd c_;
};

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
  const Eigen::Index r = kmax - kmin + 1;
  const Eigen::Index max_lag = std::max<Eigen::Index>({r - 1, std::abs(kmin), std::abs(kmax)});
  const Eigen::Index nfft = signal::fast_fft_size(l + max_lag);

  std::vector<Eigen::VectorXcd> rs, ns;
  for (Eigen::Index j = 0; j < m; ++j) rs.push_back(signal::rfft(response.col(j), nfft));
  for (Eigen::Index c = 0; c < n; ++c) ns.push_back(signal::rfft(drive.col(c), nfft));
  auto at = [&](Eigen::Index ch, Eigen::Index t) { return t >= 0 && t < l ? response(t, ch) : 0.0; };

  NormalEquations ne;
  ne.kmin = kmin;
  ne.kmax = kmax;
  ne.gram.resize(m * r, m * r);
  ne.cross.resize(m * r, n);
  ne.drive_energy = drive.squaredNorm();

  for (Eigen::Index a = 0; a < m; ++a) {
    for (Eigen::Index b = a; b < m; ++b) {
      const Correlation cab(rs[static_cast<std::size_t>(a)], rs[static_cast<std::size_t>(b)], nfft);
      auto block = ne.gram.block(a * r, b * r, r, r);
      // First row (lag i = kmin against i' = kmin + q, d = -q) and first column (the first
      // row of block (b, a), whose correlation is c_ab at the opposite lag).
      for (Eigen::Index q = 0; q < r; ++q) {
        block(0, q) = windowed_correlation(response.col(a), response.col(b), cab(-q), kmin, -q);
        block(q, 0) = windowed_correlation(response.col(b), response.col(a), cab(q), kmin, -q);
      }
      for (Eigen::Index p = 0; p + 1 < r; ++p) {
        const Eigen::Index i = kmin + p;
        for (Eigen::Index q = 0; q + 1 < r; ++q) {
          const Eigen::Index ip = kmin + q;
          block(p + 1, q + 1) = block(p, q) + at(a, -1 - i) * at(b, -1 - ip) - at(a, l - 1 - i) * at(b, l - 1 - ip);
        }
      }
      if (b != a) ne.gram.block(b * r, a * r, r, r) = block.transpose();
    }
    for (Eigen::Index c = 0; c < n; ++c) {
      const Correlation xc(rs[static_cast<std::size_t>(a)], ns[static_cast<std::size_t>(c)], nfft);
      for (Eigen::Index p = 0; p < r; ++p) ne.cross(a * r + p, c) = xc(kmin + p);
    }
  }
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
