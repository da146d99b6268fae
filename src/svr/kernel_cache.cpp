#include "kernel_cache.hpp"

#include <algorithm>
#include <cmath>

namespace rigdrive::svr::detail {

KernelRowCache::KernelRowCache(const double* x, Eigen::Index l, Eigen::Index n, const Kernel& kernel,
                               double cache_mb)
    : x_(x), l_(l), n_(n), kernel_(kernel) {
  diagonal_.resize(static_cast<std::size_t>(l));
  square_.resize(static_cast<std::size_t>(l));
  for (Eigen::Index i = 0; i < l; ++i) {
    diagonal_[static_cast<std::size_t>(i)] = evaluate(i, i);
    const Eigen::Map<const Eigen::VectorXd> xi(x + i * n, n);
    square_[static_cast<std::size_t>(i)] = xi.squaredNorm();
  }
  const double row_bytes = static_cast<double>(l) * sizeof(float);
  // Two rows at least: a pair step needs rows i and j at the same time.
  const double fit = std::floor(std::max(cache_mb, 0.0) * 1024.0 * 1024.0 / row_bytes);
  const auto slots = static_cast<std::size_t>(std::clamp(fit, 2.0, static_cast<double>(std::max<Eigen::Index>(l, 2))));
  storage_.resize(slots);
  slot_row_.assign(slots, -1);
  slot_complete_.assign(slots, false);
  slot_generation_.assign(slots, 0);
  row_slot_.assign(static_cast<std::size_t>(l), -1);
  lru_position_.resize(slots);
  for (std::size_t s = 0; s < slots; ++s) lru_position_[s] = lru_.insert(lru_.end(), static_cast<int>(s));
}

const float* KernelRowCache::row(Eigen::Index i, const std::vector<Eigen::Index>& active, bool all_active) {
  int slot = row_slot_[static_cast<std::size_t>(i)];
  if (slot >= 0) {
    const auto s = static_cast<std::size_t>(slot);
    lru_.splice(lru_.begin(), lru_, lru_position_[s]);
    if (slot_complete_[s] || (!all_active && slot_generation_[s] == generation_)) return storage_[s].data();
  } else {
    slot = lru_.back();
    const auto s = static_cast<std::size_t>(slot);
    lru_.splice(lru_.begin(), lru_, lru_position_[s]);
    if (slot_row_[s] >= 0) row_slot_[static_cast<std::size_t>(slot_row_[s])] = -1;
    slot_row_[s] = i;
    row_slot_[static_cast<std::size_t>(i)] = slot;
    if (storage_[s].empty()) storage_[s].resize(static_cast<std::size_t>(l_));
  }
  ++misses_;
  const auto s = static_cast<std::size_t>(slot);
  float* out = storage_[s].data();
  // One matrix-vector product for the dot products, then the kernel of each: much faster than a
  // kernel call per entry, and the kernel rows are most of a large training.
  const Eigen::Map<const RowMajor> X(x_, l_, n_);
  const Eigen::Map<const Eigen::VectorXd> xi(x_ + i * n_, n_);
  const double aa = square_[static_cast<std::size_t>(i)];
  // The packed copy is of the active set the solver shrank to, which it passes here each time.
  eigen_assert(all_active || !has_packed_ || packed_.rows() == static_cast<Eigen::Index>(active.size()));
  if (all_active || has_packed_) {
    // The values of the row's active entries, in the order of X (all active) or of packed_, then
    // copied or scattered into the slot.
    const Eigen::Index count = all_active ? l_ : packed_.rows();
    const Eigen::Map<const Eigen::ArrayXd> all_square(square_.data(), l_);
    const Eigen::Ref<const Eigen::ArrayXd> squares =
        all_active ? Eigen::Ref<const Eigen::ArrayXd>(all_square) : Eigen::Ref<const Eigen::ArrayXd>(packed_square_);
    if (all_active) {
      dots_.noalias() = X * xi;
    } else {
      dots_.noalias() = packed_ * xi;
    }
    if (kernel_.type == KernelType::rbf) {
      // The exp in single precision: double exp was a third of a row's cost. Under SSE2
      // (Debian's amd64 baseline) Eigen evaluates it with glibc's scalar expf, not packets, and
      // that is still the fastest of the ways measured (docs/performance.md). The row is stored
      // in single precision anyway: the exponent t <= 0 rounded to float moves e^t by at most
      // |t| e^t 2^-24 <= 2.2e-8, less than storing e^t near 1 does.
      exponent_ = (squares + aa - 2.0 * dots_.array()).max(0.0) * -kernel_.gamma;
      single_ = exponent_.cast<float>().exp();
    } else {
      single_.resize(count);
      for (Eigen::Index t = 0; t < count; ++t)
        single_(t) = static_cast<float>(kernel_.from_dot(dots_(t), aa, squares(t)));
    }
    if (all_active) {
      Eigen::Map<Eigen::ArrayXf>(out, l_) = single_;
    } else {
      for (Eigen::Index t = 0; t < count; ++t) out[packed_index_[static_cast<std::size_t>(t)]] = single_(t);
    }
  } else {
    for (const Eigen::Index j : active)
      out[j] = static_cast<float>(kernel_.from_dot(X.row(j).dot(xi), aa, square_[static_cast<std::size_t>(j)]));
  }
  slot_complete_[s] = all_active;
  slot_generation_[s] = generation_;
  return out;
}

void KernelRowCache::shrink_active_set(const std::vector<Eigen::Index>& active) {
  const auto count = static_cast<Eigen::Index>(active.size());
  packed_.resize(count, n_);
  packed_square_.resize(count);
  packed_index_ = active;
  has_packed_ = true;
  for (Eigen::Index t = 0; t < count; ++t) {
    const Eigen::Index j = active[static_cast<std::size_t>(t)];
    packed_.row(t) = Eigen::Map<const Eigen::RowVectorXd>(x_ + j * n_, n_);
    packed_square_(t) = square_[static_cast<std::size_t>(j)];
  }
}

void KernelRowCache::kernel_of_dots(Eigen::MatrixXd& dots, const Eigen::ArrayXd& row_square,
                                    const Eigen::ArrayXd& col_square) const {
  if (kernel_.type == KernelType::rbf) {
    for (Eigen::Index c = 0; c < dots.cols(); ++c)
      dots.col(c).array() = ((row_square + col_square(c) - 2.0 * dots.col(c).array()).max(0.0) * -kernel_.gamma).exp();
    return;
  }
  for (Eigen::Index c = 0; c < dots.cols(); ++c)
    for (Eigen::Index r = 0; r < dots.rows(); ++r) dots(r, c) = kernel_.from_dot(dots(r, c), row_square(r), col_square(c));
}

Eigen::MatrixXd KernelRowCache::block(const std::vector<Eigen::Index>& rows, const std::vector<Eigen::Index>& cols) const {
  auto gather = [&](const std::vector<Eigen::Index>& idx, RowMajor& x, Eigen::ArrayXd& sq) {
    x.resize(static_cast<Eigen::Index>(idx.size()), n_);
    sq.resize(static_cast<Eigen::Index>(idx.size()));
    for (std::size_t t = 0; t < idx.size(); ++t) {
      x.row(static_cast<Eigen::Index>(t)) = Eigen::Map<const Eigen::RowVectorXd>(x_ + idx[t] * n_, n_);
      sq(static_cast<Eigen::Index>(t)) = square_[static_cast<std::size_t>(idx[t])];
    }
  };
  RowMajor xr, xc;
  Eigen::ArrayXd sr, sc;
  gather(rows, xr, sr);
  gather(cols, xc, sc);
  Eigen::MatrixXd k = xr * xc.transpose();
  kernel_of_dots(k, sr, sc);
  return k;
}

void KernelRowCache::add_products(const std::vector<Eigen::Index>& rows, const std::vector<Eigen::Index>& cols,
                                  const double* weights, Eigen::Index d, double* out) const {
  if (rows.empty() || cols.empty()) return;
  const auto nc = static_cast<Eigen::Index>(cols.size());
  RowMajor xc(nc, n_);
  Eigen::ArrayXd sc(nc);
  for (Eigen::Index c = 0; c < nc; ++c) {
    const Eigen::Index j = cols[static_cast<std::size_t>(c)];
    xc.row(c) = Eigen::Map<const Eigen::RowVectorXd>(x_ + j * n_, n_);
    sc(c) = square_[static_cast<std::size_t>(j)];
  }
  const Eigen::Map<const RowMajor> W(weights, nc, d);
  // Blocks of rows keep the kernel block (block x |cols| doubles) a few MB.
  constexpr Eigen::Index kBlock = 64;
  const auto nr = static_cast<Eigen::Index>(rows.size());
  RowMajor xr(kBlock, n_);
  Eigen::ArrayXd sr(kBlock);
  for (Eigen::Index r0 = 0; r0 < nr; r0 += kBlock) {
    const Eigen::Index m = std::min(kBlock, nr - r0);
    for (Eigen::Index t = 0; t < m; ++t) {
      const Eigen::Index i = rows[static_cast<std::size_t>(r0 + t)];
      xr.row(t) = Eigen::Map<const Eigen::RowVectorXd>(x_ + i * n_, n_);
      sr(t) = square_[static_cast<std::size_t>(i)];
    }
    Eigen::MatrixXd k = xr.topRows(m) * xc.transpose();  // column-major m x |cols|: columns per col
    const Eigen::ArrayXd head = sr.head(m);
    kernel_of_dots(k, head, sc);
    Eigen::Map<RowMajor> o(out + r0 * d, m, d);
    o.noalias() += k * W;
  }
}

}  // namespace rigdrive::svr::detail
