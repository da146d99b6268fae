#pragma once
// The normal equations of the inverse FIR (paper eq. 13) without the l x (m r) regressor.
//
// Unknowns for drive channel c: h_c = [h_c1(kmin..kmax); ...; h_cm(kmin..kmax)] (response
// channel major, lag minor). The regressor row for sample k holds r_j(k - i) for j = 1..m,
// i = kmin..kmax, with r_j = 0 outside the record (the paper's zero padding). Then
//
//   [Phi^T Phi]_(a,i),(b,i') = sum_k r_a(k - i) r_b(k - i')   (lagged auto/cross-correlation)
//   [Phi^T N]_(j,i),c        = sum_t r_j(t) n_c(t + i)        (exact cross-correlation)
//
// Each Gram block follows from ONE full cross-correlation of its channel pair, lags -(r-1)..r-1
// (computed segment-wise by FFT, block_correlation.hpp, so memory is O(m^2 r) besides the data
// whatever l), with exact corrections for the samples the zero padding cuts off: its first row
// and column directly, the rest by the recursion along diagonals
//   G(i+1, i'+1) = G(i, i') + r_a(-1-i) r_b(-1-i') - r_a(l-1-i) r_b(l-1-i')
// (0-based samples; the one-channel form is Opus SILK's corrMatrix), O(m^2 r^2) after the FFTs.

#include <Eigen/Core>

namespace rigdrive::sysid {

struct NormalEquations {
  int kmin = 0;
  int kmax = 0;
  Eigen::MatrixXd gram;   // Phi^T Phi, (m r) x (m r), both triangles filled
  Eigen::MatrixXd cross;  // Phi^T N, (m r) x n
  double drive_energy = 0.0;  // ||N||_F^2, for residuals without the regressor
  // Where the time went (wall clock), for the benchmark and the fit report.
  double seconds_correlations = 0.0;  // the segment-wise FFT correlations
  double seconds_assembly = 0.0;      // edge corrections and the diagonal recursion
};

// response: l x m, drive: l x n (same l). kmin <= kmax. No checks on NaN or rank: the solver
// does those.
NormalEquations lagged_normal_equations(const Eigen::Ref<const Eigen::MatrixXd>& response,
                                        const Eigen::Ref<const Eigen::MatrixXd>& drive, int kmin, int kmax);

// The explicit l x (m r) regressor Phi in the same column order. Only for tests and for the
// benchmark's baseline: it is exactly what the fast path exists to avoid.
Eigen::MatrixXd explicit_regressor(const Eigen::Ref<const Eigen::MatrixXd>& response, int kmin, int kmax);

}  // namespace rigdrive::sysid
