// Inverse FIR identification at the paper's size and beyond: the FFT-built normal equations
// against the explicit-regressor baseline (l x m r matrix, SYRK/GEMM, Cholesky) in the same run,
// the time per phase, both Cholesky backends on the same matrix, and the peak memory for l and
// 4 l samples (it must not grow with l beyond the data).
//
//   bench_sysid_inverse_fir [--no-baseline] [--baseline-all]
//
// By default the baseline runs for the paper's case only (about half a minute on an idle core);
// --baseline-all also runs it for m = n = 4, l = 204800 (2.6 GB, minutes). It is skipped where
// its regressor would pass 3 GB; the output says so. The baseline gets the best this build
// has: OpenBLAS's dsyrk when linked (weak symbol, see below), else Eigen's rank update.

#include "rigdrive/signal/time_history.hpp"
#include "rigdrive/sysid/cholesky.hpp"
#include "rigdrive/sysid/identify.hpp"
#include "rigdrive/sysid/lagged_gram.hpp"

#include <malloc.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <cstring>
#include <fstream>
#include <random>
#include <string>

// The library links OpenBLAS privately when found; weak, so this still links without it.
extern "C" void dsyrk_(const char* uplo, const char* trans, const int* n, const int* k, const double* alpha,
                       const double* a, const int* lda, const double* beta, double* c, const int* ldc)
    __attribute__((weak));

using namespace rigdrive;
using Clock = std::chrono::steady_clock;

namespace {

double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }
// Processor time of this process (one thread: OpenBLAS serial): on a machine shared with
// compilers the wall clock measures the scheduler as much as the code, this does not.
double cpu_seconds() { return static_cast<double>(std::clock()) / CLOCKS_PER_SEC; }

// Resets the peak-RSS mark (Linux >= 4.0), so each case reports its own peak.
void reset_peak_rss() {
  std::ofstream f("/proc/self/clear_refs");
  f << "5";
}

double status_mb(const char* key) {
  std::ifstream f("/proc/self/status");
  std::string line;
  const std::size_t n = std::strlen(key);
  while (std::getline(f, line)) {
    if (line.compare(0, n, key) == 0) return std::stod(line.substr(n)) / 1024.0;
  }
  return 0.0;
}
double peak_rss_mb() { return status_mb("VmHWM:"); }
// Resident memory after handing freed heap pages back: without malloc_trim, the pages an
// earlier case freed stay resident and a later case's peak hides in them.
double rss_mb() {
  malloc_trim(0);
  return status_mb("VmRSS:");
}

// A noise run of a coupled rig: white drives, each response a short FIR of two drives plus 1 %
// sensor noise (m > n responses reuse drives with other filters).
void make_run(Eigen::Index l, Eigen::Index n, Eigen::Index m, Eigen::MatrixXd& drive, Eigen::MatrixXd& response) {
  std::mt19937 gen(7);
  std::normal_distribution<double> dist(0.0, 1.0);
  drive.resize(l, n);
  for (Eigen::Index i = 0; i < drive.size(); ++i) drive.data()[i] = dist(gen);
  response.setZero(l, m);
  for (Eigen::Index j = 0; j < m; ++j) {
    const Eigen::Index a = j % n, b = (j + 1) % n;
    const double g = 1.0 + 0.1 * static_cast<double>(j);
    for (Eigen::Index k = 2; k < l; ++k) {
      response(k, j) = g * drive(k, a) - 0.5 * drive(k - 1, a) + 0.3 * drive(k - 2, b) + 0.01 * dist(gen);
    }
  }
}

struct Ours {
  double correlations = 1e300, assembly = 1e300, normal_equations = 1e300, solve = 1e300;
  double cpu_total = 1e300;  // processor seconds of normal equations + solve, best rep
  double peak_above_data_mb = 0.0;
  Eigen::MatrixXd x;
};

// Best of `reps`: the machine is shared, the first run also pays page faults.
Ours time_ours(const Eigen::MatrixXd& response, const Eigen::MatrixXd& drive, int kmin, int kmax, int reps) {
  Ours o;
  const Eigen::Index r = kmax - kmin + 1;
  const Eigen::MatrixXd q0 = Eigen::MatrixXd::Zero(r, r);
  const double data_rss = rss_mb();
  reset_peak_rss();
  for (int rep = 0; rep < reps; ++rep) {
    const double c0 = cpu_seconds();
    auto t0 = Clock::now();
    const sysid::NormalEquations ne = sysid::lagged_normal_equations(response, drive, kmin, kmax);
    o.normal_equations = std::min(o.normal_equations, since(t0));
    o.correlations = std::min(o.correlations, ne.seconds_correlations);
    o.assembly = std::min(o.assembly, ne.seconds_assembly);
    t0 = Clock::now();
    o.x = sysid::solve_regularized(ne, q0, 0.0);
    o.solve = std::min(o.solve, since(t0));
    o.cpu_total = std::min(o.cpu_total, cpu_seconds() - c0);
  }
  o.peak_above_data_mb = peak_rss_mb() - data_rss;
  return o;
}

void compare_cholesky(const Eigen::MatrixXd& response, const Eigen::MatrixXd& drive, int kmin, int kmax) {
  const sysid::NormalEquations ne = sysid::lagged_normal_equations(response, drive, kmin, kmax);
  std::printf("  Cholesky of %ld unknowns, %ld right-hand sides (best of 3):", static_cast<long>(ne.gram.rows()),
              static_cast<long>(ne.cross.cols()));
  for (auto backend : {sysid::CholeskyBackend::Eigen, sysid::CholeskyBackend::Lapack}) {
    if (backend == sysid::CholeskyBackend::Lapack && !sysid::lapack_linked()) {
      std::printf("  %s not linked", sysid::backend_name(backend));
      continue;
    }
    double best = 1e300;
    for (int rep = 0; rep < 3; ++rep) {
      Eigen::MatrixXd a = ne.gram;
      const auto t0 = Clock::now();
      const auto res = sysid::cholesky_solve(a, ne.cross, backend);
      best = std::min(best, since(t0));
      if (!res.positive_definite) std::printf(" (not positive definite!)");
    }
    std::printf("  %s %.3f s", sysid::backend_name(backend), best);
  }
  std::printf("\n");
}

void run_case(Eigen::Index n, Eigen::Index m, int kmin, int kmax, Eigen::Index l, bool baseline) {
  const Eigen::Index r = kmax - kmin + 1;
  std::printf("\nn = %ld drives, m = %ld responses, kmin = %d, kmax = %d (r = %ld), l = %ld: %ld unknowns per drive\n",
              static_cast<long>(n), static_cast<long>(m), kmin, kmax, static_cast<long>(r), static_cast<long>(l),
              static_cast<long>(m * r));
  Eigen::MatrixXd drive, response;
  make_run(l, n, m, drive, response);
  const double data_mb = static_cast<double>(drive.size() + response.size()) * 8.0 / 1048576.0;

  const Ours ours = time_ours(response, drive, kmin, kmax, 3);
  const double total = ours.normal_equations + ours.solve;
  std::printf("  ours (best of 3): correlations %.3f s + gram assembly %.3f s + Cholesky solve %.3f s = %.3f s wall, "
              "%.3f s cpu\n",
              ours.correlations, ours.assembly, ours.solve, total, ours.cpu_total);
  std::printf("  ours: peak memory above the data %.0f MB (data %.1f MB; the Gram matrix alone %.0f MB)\n",
              ours.peak_above_data_mb, data_mb, static_cast<double>(m * r * m * r) * 8.0 / 1048576.0);
  compare_cholesky(response, drive, kmin, kmax);

  // The whole library path on TimeHistory, with normalization and the fit report.
  {
    sysid::IdentifyOptions o;
    o.kmin = kmin;
    o.kmax = kmax;
    const auto th_d = signal::TimeHistory(signal::numbered_channels(n), 204.8, drive);
    const auto th_r = signal::TimeHistory(signal::numbered_channels(m), 204.8, response);
    const auto t0 = Clock::now();
    const auto id = sysid::identify_inverse_fir(th_d, th_r, o);
    std::printf("  identify_inverse_fir (normalize + solve + fit report): %.3f s, training error ratio %.4f\n",
                since(t0), id.fit.train_error_ratio.maxCoeff());
  }

  const double phi_gb = static_cast<double>(l) * static_cast<double>(m * r) * 8.0 / 1e9;
  if (!baseline || phi_gb > 3.0) {
    std::printf("  baseline: SKIPPED (explicit regressor would be %.1f GB%s; its SYRK alone is %.2g flops)\n", phi_gb,
                phi_gb > 3.0 ? " > 3 GB limit" : "; --baseline-all runs it",
                static_cast<double>(l) * static_cast<double>(m * r) * static_cast<double>(m * r));
    return;
  }
  reset_peak_rss();
  const double c0 = cpu_seconds();
  auto t0 = Clock::now();
  const Eigen::MatrixXd phi = sysid::explicit_regressor(response, kmin, kmax);
  const double t_build = since(t0);
  t0 = Clock::now();
  Eigen::MatrixXd g = Eigen::MatrixXd::Zero(m * r, m * r);
  const char* syrk = "Eigen rank update";
  if (dsyrk_ != nullptr) {
    const int nn = static_cast<int>(m * r), kk = static_cast<int>(l);
    const double one = 1.0, zero = 0.0;
    dsyrk_("L", "T", &nn, &kk, &one, phi.data(), &kk, &zero, g.data(), &nn);
    syrk = "OpenBLAS dsyrk";
  } else {
    g.selfadjointView<Eigen::Lower>().rankUpdate(phi.transpose());
  }
  const Eigen::MatrixXd rhs = phi.transpose() * drive;
  const double t_gemm = since(t0);
  t0 = Clock::now();
  const auto chol = sysid::cholesky_solve(g, rhs);
  const double t_chol = since(t0);
  const double base = t_build + t_gemm + t_chol, base_cpu = cpu_seconds() - c0;
  std::printf("  baseline: regressor %.3f s (%.2f GB) + %s/GEMM %.3f s + Cholesky %.3f s = %.3f s wall, %.3f s cpu; "
              "peak RSS %.0f MB\n",
              t_build, phi_gb, syrk, t_gemm, t_chol, base, base_cpu, peak_rss_mb());
  std::printf("  speed-up %.1fx wall, %.1fx cpu; taps agree to %.1e (relative)\n", base / total,
              base_cpu / ours.cpu_total, (ours.x - chol.x).norm() / chol.x.norm());
}

// The paper's case at l and 4 l: time and peak memory side by side.
void memory_against_length() {
  std::printf("\nMemory against record length (n = m = 2, kmin = -400, kmax = 400):\n");
  for (Eigen::Index l : {Eigen::Index{61440}, Eigen::Index{4 * 61440}}) {
    Eigen::MatrixXd drive, response;
    make_run(l, 2, 2, drive, response);
    const Ours o = time_ours(response, drive, -400, 400, 1);
    std::printf("  l = %6ld: data %5.1f MB, peak above the data %4.0f MB, normal equations %.3f s (correlations %.3f s)\n",
                static_cast<long>(l), static_cast<double>(4 * l) * 8.0 / 1048576.0, o.peak_above_data_mb,
                o.normal_equations, o.correlations);
  }
}

}  // namespace

int main(int argc, char** argv) {
  std::setvbuf(stdout, nullptr, _IOLBF, 0);  // progress shows line by line even into a file
  bool baseline = true, baseline_all = false;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--no-baseline") == 0) {
      baseline = false;
    } else if (std::strcmp(argv[i], "--baseline-all") == 0) {
      baseline_all = true;
    } else {
      std::fprintf(stderr, "usage: %s [--no-baseline] [--baseline-all]\n", argv[0]);
      return 2;
    }
  }
  std::printf("Inverse FIR identification, Eigen %d.%d.%d (%s), single thread; solve by %s\n", EIGEN_WORLD_VERSION,
              EIGEN_MAJOR_VERSION, EIGEN_MINOR_VERSION, Eigen::SimdInstructionSetsInUse(),
              sysid::backend_name(sysid::default_cholesky_backend()));
  run_case(2, 2, -400, 400, 61440, baseline);                   // the paper: 5 min at 204.8 Hz
  memory_against_length();
  run_case(4, 4, -200, 200, 204800, baseline && baseline_all);  // 4-poster, 1000 s
  run_case(4, 12, -200, 200, 204800, baseline);                 // 12 responses, 4 actuators: > 3 GB, skipped
  return 0;
}
