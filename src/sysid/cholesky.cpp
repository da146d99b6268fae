#include "rigdrive/sysid/cholesky.hpp"

#include <Eigen/Cholesky>

#include <stdexcept>
#include <string>
#include <vector>

#ifdef RIGDRIVE_SYSID_LAPACK
// LAPACK's Fortran interface (OpenBLAS exports it); no LAPACKE needed.
extern "C" {
void dpotrf_(const char* uplo, const int* n, double* a, const int* lda, int* info);
void dpotrs_(const char* uplo, const int* n, const int* nrhs, const double* a, const int* lda, double* b,
             const int* ldb, int* info);
void dpocon_(const char* uplo, const int* n, const double* a, const int* lda, const double* anorm, double* rcond,
             double* work, int* iwork, int* info);
}
#endif

namespace rigdrive::sysid {

bool lapack_linked() {
#ifdef RIGDRIVE_SYSID_LAPACK
  return true;
#else
  return false;
#endif
}

CholeskyBackend default_cholesky_backend() { return lapack_linked() ? CholeskyBackend::Lapack : CholeskyBackend::Eigen; }

const char* backend_name(CholeskyBackend backend) {
  return backend == CholeskyBackend::Lapack ? "LAPACK dpotrf (OpenBLAS)" : "Eigen LLT";
}

namespace {

CholeskyResult eigen_solve(Eigen::MatrixXd& a, const Eigen::Ref<const Eigen::MatrixXd>& b) {
  CholeskyResult out;
  Eigen::LLT<Eigen::Ref<Eigen::MatrixXd>, Eigen::Lower> llt(a);  // in place
  if (llt.info() != Eigen::Success) return out;
  out.positive_definite = true;
  out.rcond = llt.rcond();
  out.x = llt.solve(b);
  return out;
}

#ifdef RIGDRIVE_SYSID_LAPACK
CholeskyResult lapack_solve(Eigen::MatrixXd& a, const Eigen::Ref<const Eigen::MatrixXd>& b) {
  CholeskyResult out;
  const int n = static_cast<int>(a.rows()), nrhs = static_cast<int>(b.cols()), lda = std::max(n, 1);
  if (n == 0) {
    out.positive_definite = true;
    out.x = b;
    return out;
  }
  // dpocon wants the 1-norm of the matrix itself: symmetric, from its lower triangle.
  Eigen::VectorXd col_sum = Eigen::VectorXd::Zero(n);
  for (Eigen::Index j = 0; j < n; ++j) {
    for (Eigen::Index i = j; i < n; ++i) {
      const double v = std::abs(a(i, j));
      col_sum[j] += v;
      if (i != j) col_sum[i] += v;
    }
  }
  const double anorm = col_sum.maxCoeff();
  int info = 0;
  dpotrf_("L", &n, a.data(), &lda, &info);
  if (info != 0) return out;  // info > 0: leading minor of that order not positive definite
  std::vector<double> work(static_cast<std::size_t>(3 * n));
  std::vector<int> iwork(static_cast<std::size_t>(n));
  dpocon_("L", &n, a.data(), &lda, &anorm, &out.rcond, work.data(), iwork.data(), &info);
  out.x = b;
  dpotrs_("L", &n, &nrhs, a.data(), &lda, out.x.data(), &lda, &info);
  if (info != 0) throw std::logic_error("cholesky: dpotrs rejected its arguments (info " + std::to_string(info) + ")");
  out.positive_definite = true;
  return out;
}
#endif

}  // namespace

CholeskyResult cholesky_solve(Eigen::MatrixXd& a, const Eigen::Ref<const Eigen::MatrixXd>& b,
                              CholeskyBackend backend) {
  if (a.rows() != a.cols() || b.rows() != a.rows()) {
    throw std::invalid_argument("cholesky: matrix is " + std::to_string(a.rows()) + "x" + std::to_string(a.cols()) +
                                ", right-hand side has " + std::to_string(b.rows()) + " rows");
  }
  if (backend == CholeskyBackend::Eigen) return eigen_solve(a, b);
#ifdef RIGDRIVE_SYSID_LAPACK
  return lapack_solve(a, b);
#else
  throw std::logic_error("cholesky: the LAPACK backend is not linked into this build (install libopenblas-serial-dev)");
#endif
}

}  // namespace rigdrive::sysid
