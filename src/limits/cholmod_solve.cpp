#include "cholmod_solve.hpp"

#include <cholmod.h>

#include <cmath>
#include <cstring>
#include <memory>
#include <sstream>
#include <string>

namespace rigdrive::limits::detail {

namespace {

// cholmod_common and the objects allocated through it, released in reverse order.
class Cholmod {
 public:
  Cholmod() {
    cholmod_start(&common_);
    // The matrix is banded in its natural order: any fill-reducing permutation can only match
    // the band, and AMD/METIS on a few million nonzeros cost more than the factorization saves.
    common_.nmethods = 1;
    common_.method[0].ordering = CHOLMOD_NATURAL;
    common_.postorder = 0;
    common_.print = 0;
  }
  ~Cholmod() {
    if (x_) cholmod_free_dense(&x_, &common_);
    if (b_) cholmod_free_dense(&b_, &common_);
    if (factor_) cholmod_free_factor(&factor_, &common_);
    if (a_) cholmod_free_sparse(&a_, &common_);
    cholmod_finish(&common_);
  }
  Cholmod(const Cholmod&) = delete;
  Cholmod& operator=(const Cholmod&) = delete;

  cholmod_common common_;
  cholmod_sparse* a_ = nullptr;
  cholmod_factor* factor_ = nullptr;
  cholmod_dense* b_ = nullptr;
  cholmod_dense* x_ = nullptr;
};

std::string window_label(const WindowSystem& s) {
  std::ostringstream os;
  os << "samples " << s.first << ".." << s.first + s.length - 1 << " (" << s.unknowns() << " unknowns)";
  return os.str();
}

}  // namespace

CholmodResult cholmod_solve(const WindowSystem& s) {
  const auto unknowns = static_cast<std::size_t>(s.unknowns());
  const std::size_t nnz = s.value.size();
  Cholmod c;
  c.a_ = cholmod_allocate_sparse(unknowns, unknowns, nnz, 1, 1, -1, CHOLMOD_REAL, &c.common_);
  if (!c.a_) throw DriveSolveError("limits: CHOLMOD could not allocate the normal equations of " + window_label(s));
  std::memcpy(c.a_->p, s.col_start.data(), s.col_start.size() * sizeof(int));
  std::memcpy(c.a_->i, s.row.data(), nnz * sizeof(int));
  std::memcpy(c.a_->x, s.value.data(), nnz * sizeof(double));

  c.factor_ = cholmod_analyze(c.a_, &c.common_);
  if (!c.factor_) throw DriveSolveError("limits: CHOLMOD analysis failed for " + window_label(s));
  const int ok = cholmod_factorize(c.a_, c.factor_, &c.common_);
  if (!ok || c.common_.status == CHOLMOD_NOT_POSDEF || c.factor_->minor < c.factor_->n) {
    throw DriveSolveError(
        "limits: the drive's normal equations over " + window_label(s) +
        " are not positive definite: the forward model does not determine every drive sample (an actuator with no "
        "effect on any response, or lambda = 0 with a model that cannot tell some drive apart from zero); "
        "use lambda > 0 (e.g. 1e-4)");
  }
  if (c.common_.status < CHOLMOD_OK) {
    throw DriveSolveError("limits: CHOLMOD factorization failed (status " + std::to_string(c.common_.status) +
                          ") for " + window_label(s));
  }
  CholmodResult out;
  out.reciprocal_condition = cholmod_rcond(c.factor_, &c.common_);

  c.b_ = cholmod_allocate_dense(unknowns, 1, unknowns, CHOLMOD_REAL, &c.common_);
  if (!c.b_) throw DriveSolveError("limits: CHOLMOD could not allocate the right-hand side of " + window_label(s));
  std::memcpy(c.b_->x, s.rhs.data(), unknowns * sizeof(double));
  c.x_ = cholmod_solve(CHOLMOD_A, c.factor_, c.b_, &c.common_);
  if (!c.x_) throw DriveSolveError("limits: CHOLMOD solve failed for " + window_label(s));
  out.x = Eigen::Map<const Eigen::VectorXd>(static_cast<const double*>(c.x_->x), s.unknowns());
  if (!out.x.allFinite()) {
    throw DriveSolveError("limits: the drive solved over " + window_label(s) +
                          " is not finite: the normal equations are too ill-conditioned (reciprocal condition " +
                          std::to_string(out.reciprocal_condition) + "); increase lambda");
  }
  return out;
}

}  // namespace rigdrive::limits::detail
