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
  // One matrix-vector product for the dot products, then the kernel of each: ~4x faster than a
  // kernel call per entry (bench_svr_smo), and the kernel rows are most of a large training.
  using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  const Eigen::Map<const RowMajor> X(x_, l_, n_);
  const Eigen::Map<const Eigen::VectorXd> xi(x_ + i * n_, n_);
  const double aa = square_[static_cast<std::size_t>(i)];
  if (all_active && kernel_.type == KernelType::rbf) {
    // Eigen's vectorized exp, a packet of doubles at a time: glibc's scalar exp was a third of a
    // row's cost (perf, l = 10000), and the rows are most of a large training.
    const Eigen::Map<const Eigen::ArrayXd> sq(square_.data(), l_);
    dots_.noalias() = X * xi;
    exponent_ = (sq + aa - 2.0 * dots_.array()).max(0.0) * -kernel_.gamma;
    Eigen::Map<Eigen::ArrayXf>(out, l_) = exponent_.exp().cast<float>();
  } else if (all_active) {
    dots_.noalias() = X * xi;
    for (Eigen::Index j = 0; j < l_; ++j)
      out[j] = static_cast<float>(kernel_.from_dot(dots_(j), aa, square_[static_cast<std::size_t>(j)]));
  } else {
    for (const Eigen::Index j : active)
      out[j] = static_cast<float>(kernel_.from_dot(X.row(j).dot(xi), aa, square_[static_cast<std::size_t>(j)]));
  }
  slot_complete_[s] = all_active;
  slot_generation_[s] = generation_;
  return out;
}

}  // namespace rigdrive::svr::detail
