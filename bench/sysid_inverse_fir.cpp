// Inverse FIR identification at the paper's size and beyond: the FFT-built normal equations
// against the explicit-regressor baseline (l x m r matrix, SYRK/GEMM, Cholesky) in the same run.
//
//   bench_sysid_inverse_fir [--no-baseline] [--lapack]
//
// --lapack also times LAPACK's dpotrf/dpotrs (liblapack.so.3 through dlopen, whichever
// implementation Debian's alternatives select) beside Eigen's LLT on the same matrix.
// The explicit baseline is skipped where its regressor would pass 3 GB; the output says so.

#include "rigdrive/signal/time_history.hpp"
#include "rigdrive/sysid/identify.hpp"
#include "rigdrive/sysid/lagged_gram.hpp"

#include <Eigen/Cholesky>

#include <dlfcn.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <random>
#include <string>

using namespace rigdrive;
using Clock = std::chrono::steady_clock;

namespace {

double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// Resets the peak-RSS mark (Linux >= 4.0), so each case reports its own peak.
void reset_peak_rss() {
  std::ofstream f("/proc/self/clear_refs");
  f << "5";
}

double peak_rss_mb() {
  std::ifstream f("/proc/self/status");
  std::string line;
  while (std::getline(f, line)) {
    if (line.rfind("VmHWM:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;
  }
  return 0.0;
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

using potrf_t = void (*)(const char*, const int*, double*, const int*, int*);
using potrs_t = void (*)(const char*, const int*, const int*, const double*, const int*, double*, const int*, int*);

void time_lapack(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b, double eigen_seconds) {
  void* lib = dlopen("liblapack.so.3", RTLD_NOW);
  if (!lib) {
    std::printf("  LAPACK: not loadable (%s)\n", dlerror());
    return;
  }
  auto potrf = reinterpret_cast<potrf_t>(dlsym(lib, "dpotrf_"));
  auto potrs = reinterpret_cast<potrs_t>(dlsym(lib, "dpotrs_"));
  Dl_info info{};
  dladdr(reinterpret_cast<void*>(potrf), &info);
  Eigen::MatrixXd f = a, x = b;
  const int nn = static_cast<int>(a.rows()), nrhs = static_cast<int>(b.cols());
  int err = 0;
  const auto t0 = Clock::now();
  potrf("L", &nn, f.data(), &nn, &err);
  if (err == 0) potrs("L", &nn, &nrhs, f.data(), &nn, x.data(), &nn, &err);
  const double s = since(t0);
  std::printf("  LAPACK dpotrf+dpotrs (%s): %.3f s  vs Eigen LLT %.3f s  (info %d)\n",
              info.dli_fname ? info.dli_fname : "?", s, eigen_seconds, err);
}

void run_case(Eigen::Index n, Eigen::Index m, int kmin, int kmax, Eigen::Index l, bool baseline, bool lapack) {
  const Eigen::Index r = kmax - kmin + 1;
  std::printf("\nn = %ld drives, m = %ld responses, kmin = %d, kmax = %d (r = %ld), l = %ld: %ld unknowns per drive\n",
              static_cast<long>(n), static_cast<long>(m), kmin, kmax, static_cast<long>(r), static_cast<long>(l),
              static_cast<long>(m * r));
  Eigen::MatrixXd drive, response;
  reset_peak_rss();
  make_run(l, n, m, drive, response);
  const double rss_data = peak_rss_mb();

  // Best of three: the machine is shared, the first run also pays page faults.
  double t_ne = 1e300, t_solve = 1e300;
  sysid::NormalEquations ne;
  Eigen::MatrixXd x;
  const Eigen::MatrixXd q0 = Eigen::MatrixXd::Zero(r, r);
  for (int rep = 0; rep < 3; ++rep) {
    auto t0 = Clock::now();
    ne = sysid::lagged_normal_equations(response, drive, kmin, kmax);
    t_ne = std::min(t_ne, since(t0));
    t0 = Clock::now();
    x = sysid::solve_regularized(ne, q0, 0.0);
    t_solve = std::min(t_solve, since(t0));
  }
  const double rss_fast = peak_rss_mb();
  std::printf("  ours (best of 3): normal equations %.3f s + Cholesky solve %.3f s = %.3f s; peak RSS %.0f MB "
              "(data alone %.0f MB)\n",
              t_ne, t_solve, t_ne + t_solve, rss_fast, rss_data);
  auto t0 = Clock::now();

  // The whole library path on TimeHistory, with normalization and the fit report.
  {
    sysid::IdentifyOptions o;
    o.kmin = kmin;
    o.kmax = kmax;
    const auto th_d = signal::TimeHistory(signal::numbered_channels(n), 204.8, drive);
    const auto th_r = signal::TimeHistory(signal::numbered_channels(m), 204.8, response);
    t0 = Clock::now();
    const auto id = sysid::identify_inverse_fir(th_d, th_r, o);
    std::printf("  identify_inverse_fir (normalize + solve + fit report): %.3f s, training error ratio %.4f\n",
                since(t0), id.fit.train_error_ratio.maxCoeff());
  }

  if (lapack) {
    Eigen::MatrixXd a = ne.gram;
    t0 = Clock::now();
    Eigen::LLT<Eigen::MatrixXd> llt(a);
    const Eigen::MatrixXd xe = llt.solve(ne.cross);
    time_lapack(ne.gram, ne.cross, since(t0));
  }

  const double phi_gb = static_cast<double>(l) * static_cast<double>(m * r) * 8.0 / 1e9;
  if (!baseline || phi_gb > 3.0) {
    std::printf("  baseline: SKIPPED (explicit regressor would be %.1f GB%s; its SYRK alone is %.2g flops)\n", phi_gb,
                baseline ? " > 3 GB limit" : ", --no-baseline",
                static_cast<double>(l) * static_cast<double>(m * r) * static_cast<double>(m * r));
    return;
  }
  t0 = Clock::now();
  const Eigen::MatrixXd phi = sysid::explicit_regressor(response, kmin, kmax);
  const double t_build = since(t0);
  t0 = Clock::now();
  Eigen::MatrixXd g = Eigen::MatrixXd::Zero(m * r, m * r);
  g.selfadjointView<Eigen::Lower>().rankUpdate(phi.transpose());
  const Eigen::MatrixXd rhs = phi.transpose() * drive;
  const double t_gemm = since(t0);
  t0 = Clock::now();
  Eigen::LLT<Eigen::MatrixXd, Eigen::Lower> llt(g);
  const Eigen::MatrixXd xb = llt.solve(rhs);
  const double t_chol = since(t0);
  const double total = t_build + t_gemm + t_chol;
  std::printf("  baseline: regressor %.3f s (%.2f GB) + SYRK/GEMM %.3f s + Cholesky %.3f s = %.3f s; peak RSS %.0f MB\n",
              t_build, phi_gb, t_gemm, t_chol, total, peak_rss_mb());
  std::printf("  speed-up %.1fx; taps agree to %.1e (relative)\n", total / (t_ne + t_solve),
              (x - xb).norm() / xb.norm());
}

}  // namespace

int main(int argc, char** argv) {
  std::setvbuf(stdout, nullptr, _IOLBF, 0);  // progress shows line by line even into a file
  bool baseline = true, lapack = false;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--no-baseline") == 0) baseline = false;
    else if (std::strcmp(argv[i], "--lapack") == 0) lapack = true;
    else {
      std::fprintf(stderr, "usage: %s [--no-baseline] [--lapack]\n", argv[0]);
      return 2;
    }
  }
  std::printf("Inverse FIR identification, Eigen %d.%d.%d, single thread, %s\n", EIGEN_WORLD_VERSION,
              EIGEN_MAJOR_VERSION, EIGEN_MINOR_VERSION, Eigen::SimdInstructionSetsInUse());
  run_case(2, 2, -400, 400, 61440, baseline, lapack);   // the paper: 5 min at 204.8 Hz
  run_case(4, 4, -200, 200, 204800, baseline, lapack);  // 4-poster, 1000 s
  run_case(4, 12, -200, 200, 204800, baseline, lapack); // 12 responses, 4 actuators
  return 0;
}
