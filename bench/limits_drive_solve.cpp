// Time per 60 s window (204.8 Hz, 12288 samples per channel) of the drive solve through the
// forward model, for n = 2 and 4 actuators (square rigs):
//   CHOLMOD  the unconstrained solve (assembly of the banded normal equations + factor + solve),
//   Ipopt    the same problem with stroke, velocity and acceleration limits that bind,
//   dense    Eigen's LLT of the same normal equations, as a dense matrix, in the same run.
// The dense matrix of a 60 s window has (12288 n)^2 entries (4.8 GB at n = 2, 19 GB at n = 4):
// not sensible, so it is timed on a shorter window of the same problem and extrapolated by the
// cube of the unknowns, printed as an extrapolation.
//
// usage: bench_limits_drive_solve [--taps K] [--seconds S] [--dense-unknowns N] [--ipopt-seconds-n4 T]
// Defaults K = 50 (a 0.25 s forward FIR), S = 60, N = 3072, T = 20: Ipopt at n = 4 runs on a 20 s
// window and its time is scaled linearly to S (banded factorizations cost linear in the window;
// printed as an extrapolation); T = 0 times the full window (about 1 min on an idle core, 3 on a
// loaded one). Measured here with defaults: about 2 minutes, 5 engineers sharing 2 cores.

#include "../src/limits/cholmod_solve.hpp"
#include "../src/limits/drive_problem.hpp"

#include "rigdrive/limits/clip.hpp"
#include "rigdrive/limits/constrain.hpp"
#include "rigdrive/signal/metrics.hpp"

#include <Eigen/Cholesky>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <numbers>
#include <random>
#include <string>
#include <sys/utsname.h>
#include <thread>

using namespace rigdrive;

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

limits::ForwardModel rig_model(Eigen::Index n, int max_lag, double fs) {
  std::vector<Eigen::MatrixXd> taps(static_cast<std::size_t>(max_lag) + 1, Eigen::MatrixXd::Zero(n, n));
  for (Eigen::Index j = 0; j < n; ++j) {
    for (Eigen::Index c = 0; c < n; ++c) {
      const double f = 4.0 + 3.0 * static_cast<double>(j) + 1.5 * static_cast<double>(c);
      const double gain = j == c ? 1.0 : 0.3;
      for (int i = 1; i <= max_lag; ++i) {
        taps[static_cast<std::size_t>(i)](j, c) =
            10.0 * gain * std::exp(-5.0 * i / (max_lag + 1.0)) * std::sin(2.0 * std::numbers::pi * f * i / fs);
      }
    }
    taps[0](j, j) = 0.5;
  }
  return limits::ForwardModel(std::move(taps), fs);
}

signal::TimeHistory road(Eigen::Index samples, Eigen::Index n, double fs) {
  std::mt19937 gen(7);
  std::uniform_real_distribution<double> freq(0.3, 8.0), phase(0.0, 2.0 * std::numbers::pi);
  Eigen::MatrixXd x = Eigen::MatrixXd::Zero(samples, n);
  for (Eigen::Index c = 0; c < n; ++c) {
    for (int s = 0; s < 6; ++s) {
      const double f = freq(gen), ph = phase(gen);
      for (Eigen::Index k = 0; k < samples; ++k) x(k, c) += 0.005 * std::sin(2.0 * std::numbers::pi * f * static_cast<double>(k) / fs + ph);
    }
  }
  return signal::TimeHistory(signal::numbered_channels(n, "m"), fs, x);
}

}  // namespace

int main(int argc, char** argv) {
  int max_lag = 50;
  double seconds = 60.0;
  Eigen::Index dense_unknowns = 3072;
  double ipopt_seconds_n4 = 20.0;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--taps")) max_lag = std::atoi(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--seconds")) seconds = std::atof(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--dense-unknowns")) dense_unknowns = std::atol(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--ipopt-seconds-n4")) ipopt_seconds_n4 = std::atof(argv[i + 1]);
    else {
      std::fprintf(stderr, "usage: %s [--taps K] [--seconds S] [--dense-unknowns N] [--ipopt-seconds-n4 T]\n", argv[0]);
      return 2;
    }
  }
  const double fs = 204.8;
  const auto samples = static_cast<Eigen::Index>(std::llround(seconds * fs));
  utsname u{};
  uname(&u);
  std::printf("limits drive solve: %.0f s window at %.1f Hz (%ld samples per channel), forward FIR lags 0..%d\n",
              seconds, fs, static_cast<long>(samples), max_lag);
  std::printf("machine: %s %s, %u hardware threads (shared; CHOLMOD and MUMPS single-threaded here)\n", u.sysname,
              u.machine, std::thread::hardware_concurrency());
  for (const Eigen::Index n : {Eigen::Index{2}, Eigen::Index{4}}) {
    const limits::ForwardModel model = rig_model(n, max_lag, fs);
    const signal::TimeHistory target = model.apply(road(samples, n, fs));
    limits::DriveSolveOptions so;
    so.lambda = 1e-4;
    std::printf("\nn = %ld actuators, %ld unknowns\n", static_cast<long>(n), static_cast<long>(samples * n));

    auto t0 = std::chrono::steady_clock::now();
    const limits::DriveSolution free = limits::solve_drive(model, target, so);
    const double t_cholmod = seconds_since(t0);
    const limits::detail::DriveProblem p = limits::detail::make_problem(model, target, so);
    const Eigen::MatrixXd zero = Eigen::MatrixXd::Zero(samples, n);
    t0 = std::chrono::steady_clock::now();
    const limits::detail::WindowSystem full = limits::detail::build_window(p, 0, samples, zero);
    const double t_assembly = seconds_since(t0);
    std::printf("  CHOLMOD   %8.3f s per window (assembly %.3f s, %zu nonzeros in the lower triangle), "
                "error ratio through the model %.2e\n",
                t_cholmod, t_assembly, full.value.size(), free.predicted_error_ratio.maxCoeff());

    // Ipopt with limits that bind: 60 % of the stroke the free drive needs.
    const double peak = free.drive.data().cwiseAbs().maxCoeff();
    std::vector<limits::ActuatorLimits> lim;
    for (Eigen::Index c = 0; c < n; ++c) {
      limits::ActuatorLimits a;
      a.stroke_min_m = -0.6 * peak;
      a.stroke_max_m = 0.6 * peak;
      a.max_velocity_m_s = 1.0;
      a.max_acceleration_m_s2 = 100.0;
      lim.push_back(a);
    }
    limits::ConstrainOptions co;
    co.solve = so;
    co.window_s = 0.0;  // the whole window in one Ipopt problem
    co.skip_when_feasible = false;
    const bool shorter = n == 4 && ipopt_seconds_n4 > 0.0 && ipopt_seconds_n4 < seconds;
    const Eigen::Index ipopt_samples = shorter ? static_cast<Eigen::Index>(std::llround(ipopt_seconds_n4 * fs)) : samples;
    const signal::TimeHistory ipopt_target = target.segment(0, ipopt_samples);
    const limits::ConstrainedDrive c = limits::constrain_drive(model, ipopt_target, lim, co);
    const Eigen::VectorXd e_clip = signal::rms_error_ratio(
        ipopt_target.data(), model.apply(limits::clip_drive(c.unconstrained.drive, lim).data()));
    std::printf("  Ipopt     %8.3f s per %.0f s window (%d iterations, stroke limited to 60 %% of the free drive's peak); "
                "error ratio through the model: constrained %.4f, clipped %.4f\n",
                c.seconds, static_cast<double>(ipopt_samples) / fs, c.iterations, c.predicted_error_ratio.mean(),
                e_clip.mean());
    if (shorter) {
      std::printf("  Ipopt     %8.1f s per %.0f s window: EXTRAPOLATED linearly from the %.0f s window, not measured "
                  "(--ipopt-seconds-n4 0 measures it)\n",
                  c.seconds * seconds / ipopt_seconds_n4, seconds, ipopt_seconds_n4);
    }

    // Dense LLT of the same normal equations on a window of dense_unknowns unknowns.
    const Eigen::Index short_samples = std::min(samples, dense_unknowns / n);
    const limits::detail::WindowSystem s = limits::detail::build_window(p, 0, short_samples, zero);
    Eigen::MatrixXd dense = Eigen::MatrixXd::Zero(s.unknowns(), s.unknowns());
    for (Eigen::Index j = 0; j < s.unknowns(); ++j) {
      for (int e = s.col_start[static_cast<std::size_t>(j)]; e < s.col_start[static_cast<std::size_t>(j) + 1]; ++e) {
        dense(s.row[static_cast<std::size_t>(e)], j) = s.value[static_cast<std::size_t>(e)];
      }
    }
    t0 = std::chrono::steady_clock::now();
    const Eigen::LLT<Eigen::MatrixXd, Eigen::Lower> llt(dense);
    const Eigen::VectorXd x_dense = llt.solve(s.rhs);
    const double t_dense = seconds_since(t0);
    t0 = std::chrono::steady_clock::now();
    const limits::detail::CholmodResult x_sparse = limits::detail::cholmod_solve(s);
    const double t_sparse_short = seconds_since(t0);
    const double ratio = static_cast<double>(samples * n) / static_cast<double>(s.unknowns());
    std::printf("  dense     %8.3f s on a %.2f s window (%ld unknowns; CHOLMOD there %.4f s, same drive to %.1e)\n",
                t_dense, static_cast<double>(short_samples) / fs, static_cast<long>(s.unknowns()), t_sparse_short,
                (x_dense - x_sparse.x).norm() / x_sparse.x.norm());
    std::printf("  dense     %8.1f s per %.0f s window: EXTRAPOLATED by (unknowns)^3 = x%.0f, not measured; "
                "its matrix alone would take %.1f GB\n",
                t_dense * ratio * ratio * ratio, seconds, ratio * ratio * ratio,
                8.0 * static_cast<double>(samples * n) * static_cast<double>(samples * n) / 1e9);
  }
  return 0;
}
