#pragma once
// LRU cache of kernel rows K(i, .) in single precision (as LIBSVM's Qfloat), bounded in MB.
// Private to the SMO solver.
//
// While shrinking is on, rows are computed only at the active indices; such a partial row stays
// valid as long as the active set only shrinks, which is why `grow_active_set()` (the un-shrink)
// invalidates the partial rows.

#include "rigdrive/svr/kernel.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <list>
#include <vector>

namespace rigdrive::svr::detail {

class KernelRowCache {
 public:
  // x: l x n row-major (sample i at x + i n); must outlive the cache.
  KernelRowCache(const double* x, Eigen::Index l, Eigen::Index n, const Kernel& kernel, double cache_mb);

  // Row i, valid at every index of `active` (all indices when all_active).
  const float* row(Eigen::Index i, const std::vector<Eigen::Index>& active, bool all_active);
  double diagonal(Eigen::Index i) const { return diagonal_[static_cast<std::size_t>(i)]; }
  double evaluate(Eigen::Index i, Eigen::Index j) const { return kernel_(x_ + i * n_, x_ + j * n_, n_); }
  // The solver set rows aside: partial rows are computed on `active` alone, from a packed copy of
  // its inputs (one matrix-vector product, as for a whole row).
  void shrink_active_set(const std::vector<Eigen::Index>& active);
  // Every row is active again: partial rows are invalid from now on.
  void grow_active_set() {
    ++generation_;
    packed_.resize(0, 0);
    has_packed_ = false;
  }
  // out(r, :) += sum_c K(rows[r], cols[c]) weights(c, :), weights row-major |cols| x d, out
  // row-major |rows| x d: the gradients of the rows set aside, rebuilt in blocks of matrix
  // products instead of |rows| |cols| kernel calls.
  void add_products(const std::vector<Eigen::Index>& rows, const std::vector<Eigen::Index>& cols,
                    const double* weights, Eigen::Index d, double* out) const;

  // K(rows, cols) in double, |rows| x |cols| (Newton's finish: a few thousand).
  Eigen::MatrixXd block(const std::vector<Eigen::Index>& rows, const std::vector<Eigen::Index>& cols) const;

  Eigen::Index slots() const { return static_cast<Eigen::Index>(slot_row_.size()); }
  std::int64_t misses() const { return misses_; }

 private:
  const double* x_;
  Eigen::Index l_, n_;
  Kernel kernel_;
  std::vector<double> diagonal_;
  std::vector<double> square_;  // |x_i|^2
  Eigen::VectorXd dots_;        // scratch: X x_i
  Eigen::ArrayXd exponent_;     // scratch: -gamma |x_i - x_j|^2
  Eigen::ArrayXf single_;       // scratch: a row's values before they are copied or scattered
  using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  RowMajor packed_;                      // inputs of the active rows, when some are set aside
  bool has_packed_ = false;              // packed_ holds the active set shrink_active_set saw
  Eigen::ArrayXd packed_square_;
  std::vector<Eigen::Index> packed_index_;
  // k of a block: dots (rows x cols) and the squares of both sides -> kernel values in place.
  void kernel_of_dots(Eigen::MatrixXd& dots, const Eigen::ArrayXd& row_square,
                      const Eigen::ArrayXd& col_square) const;
  std::vector<std::vector<float>> storage_;  // per slot, allocated on first use
  std::vector<Eigen::Index> slot_row_;       // row held by a slot, -1 if none
  std::vector<bool> slot_complete_;
  std::vector<std::uint64_t> slot_generation_;
  std::vector<int> row_slot_;                // slot holding a row, -1 if none
  std::list<int> lru_;                       // front = most recently used slot
  std::vector<std::list<int>::iterator> lru_position_;
  std::uint64_t generation_ = 0;
  std::int64_t misses_ = 0;
};

}  // namespace rigdrive::svr::detail
