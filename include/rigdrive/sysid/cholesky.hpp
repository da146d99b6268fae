#pragma once
// The one dense factorization of the identification, (G + gamma Q) X = Phi^T N with the n drive
// channels as right-hand sides, behind a small switch so the benchmark can time both backends
// on the same matrix:
//   - Eigen: Eigen::LLT, always available, vectorized only for the instruction set the library
//     is compiled for (SSE2 on a generic Debian build).
//   - Lapack: dpotrf/dpocon/dpotrs of OpenBLAS (libopenblas-serial-dev), linked when its
//     pkg-config file is found at configure time. OpenBLAS picks its kernels for the CPU at run
//     time (AVX2, AVX-512), which a generic build of Eigen cannot; the serial build keeps the
//     solve on one core, as the rest of the identification.
// The default is Lapack when linked, else Eigen.

#include <Eigen/Core>

namespace rigdrive::sysid {

enum class CholeskyBackend { Eigen, Lapack };

bool lapack_linked();
CholeskyBackend default_cholesky_backend();
const char* backend_name(CholeskyBackend backend);

struct CholeskyResult {
  bool positive_definite = false;  // false: the factorization broke down, x is empty
  double rcond = 0.0;              // reciprocal 1-norm condition estimate of a, 0 when not positive definite
  Eigen::MatrixXd x;               // a^-1 b
};

// Solves a x = b for symmetric a, reading only its lower triangle; `a` is overwritten by its
// factor. Throws std::invalid_argument on mismatched sizes, std::logic_error when Lapack is
// asked for but not linked.
CholeskyResult cholesky_solve(Eigen::MatrixXd& a, const Eigen::Ref<const Eigen::MatrixXd>& b,
                              CholeskyBackend backend = default_cholesky_backend());

}  // namespace rigdrive::sysid
