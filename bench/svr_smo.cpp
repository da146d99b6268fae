// Our SMO beside LIBSVM in the same run, same data, kernel, C, eps, tolerance and cache:
// l samples (default 10000) of 40 inputs, RBF gamma 0.025, C 1, eps 0.1, tol 1e-3, 100 MB cache,
// on a smooth nonlinear vector function with noise. Every row prints our figure, LIBSVM's and
// the goal it is held to (docs/performance.md says what each figure is):
//   d = 1:   one epsilon-SVR each; goal: LIBSVM's dual objective, at least its speed.
//   d = 2,4: one VV-SVR (p = 2) against d separate LIBSVM models; goal: >= 1.5x faster with
//            comparable test error (one VV-SVR shares every kernel evaluation).
// Usage: bench_svr_smo [--quick] [--warm] [l] [d...]     e.g. bench_svr_smo 10000 1 2 4
//   --quick  l = 2000 (about half a minute on an idle core; l = 10000 takes a few minutes)
//   --warm   also a warm-start row per d: train on 0.9 l, then on l cold and warm from that dual
//            (what observe-adapt does when a record is added)
#include "rigdrive/svr/train.hpp"

#include <libsvm/svm.h>

#include <chrono>
#include <ctime>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

using namespace rigdrive::svr;

namespace {

constexpr int kInputs = 40;

struct Data {
  Eigen::MatrixXd x, y;
};

// f_k(x) = sin(a_k.x) + 0.5 cos(b_k.x) (a_k.x)/2, a_k, b_k fixed random directions of norm ~2.5.
Data make(Eigen::Index l, Eigen::Index d, double noise, unsigned seed) {
  std::mt19937 dirs(12345);
  std::normal_distribution<double> nd(0.0, 1.0);
  Eigen::MatrixXd A(d, kInputs), B(d, kInputs);
  for (Eigen::Index k = 0; k < d; ++k)
    for (int c = 0; c < kInputs; ++c) {
      A(k, c) = nd(dirs) * 2.5 / std::sqrt(kInputs);
      B(k, c) = nd(dirs) * 2.5 / std::sqrt(kInputs);
    }
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> in(-1.0, 1.0), e(-noise, noise);
  Data out{Eigen::MatrixXd(l, kInputs), Eigen::MatrixXd(l, d)};
  for (Eigen::Index i = 0; i < l; ++i) {
    for (int c = 0; c < kInputs; ++c) out.x(i, c) = std::sqrt(3.0) * in(rng);  // unit variance
    for (Eigen::Index k = 0; k < d; ++k) {
      const double a = A.row(k).dot(out.x.row(i)), b = B.row(k).dot(out.x.row(i));
      out.y(i, k) = std::sin(a) + 0.25 * std::cos(b) * a + e(rng);
    }
  }
  return out;
}

// CPU time of this (single-threaded) process: on a shared, loaded machine the fairer clock for
// a ratio, since the two solvers run seconds apart under whatever load there is then.
double cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

std::string libsvm_log;
void capture(const char* s) { libsvm_log += s; }

// One LIBSVM epsilon-SVR per output on the standardized inputs; returns test predictions.
Eigen::MatrixXd run_libsvm(const Eigen::MatrixXd& zx, const Eigen::MatrixXd& y, const Eigen::MatrixXd& zt,
                           double& seconds, double& cpu, double& obj0, long& nsv0, long& iterations) {
  const int l = static_cast<int>(zx.rows());
  std::vector<std::vector<svm_node>> nodes(static_cast<std::size_t>(l));
  std::vector<svm_node*> rows(static_cast<std::size_t>(l));
  for (int i = 0; i < l; ++i) {
    for (int c = 0; c < kInputs; ++c) nodes[static_cast<std::size_t>(i)].push_back({c + 1, zx(i, c)});
    nodes[static_cast<std::size_t>(i)].push_back({-1, 0.0});
    rows[static_cast<std::size_t>(i)] = nodes[static_cast<std::size_t>(i)].data();
  }
  svm_parameter param{};
  param.svm_type = EPSILON_SVR;
  param.kernel_type = RBF;
  param.gamma = 0.025;
  param.C = 1.0;
  param.p = 0.1;
  param.eps = 1e-3;
  param.cache_size = 100;
  param.shrinking = 1;
  svm_set_print_string_function(capture);
  Eigen::MatrixXd pred(zt.rows(), y.cols());
  seconds = 0;
  cpu = 0;
  iterations = 0;
  std::vector<svm_node> q(kInputs + 1);
  for (Eigen::Index k = 0; k < y.cols(); ++k) {
    std::vector<double> yy(y.col(k).data(), y.col(k).data() + l);
    svm_problem prob{l, yy.data(), rows.data()};
    libsvm_log.clear();
    const auto t0 = std::chrono::steady_clock::now();
    const double c0 = cpu_seconds();
    svm_model* m = svm_train(&prob, &param);
    cpu += cpu_seconds() - c0;
    seconds += seconds_since(t0);
    const auto it = libsvm_log.find("#iter = ");
    if (it != std::string::npos) iterations += std::strtol(libsvm_log.c_str() + it + 8, nullptr, 10);
    if (k == 0) {
      const auto pos = libsvm_log.find("obj = ");
      obj0 = pos == std::string::npos ? NAN : std::strtod(libsvm_log.c_str() + pos + 6, nullptr);
      nsv0 = svm_get_nr_sv(m);
    }
    for (Eigen::Index r = 0; r < zt.rows(); ++r) {
      for (int c = 0; c < kInputs; ++c) q[static_cast<std::size_t>(c)] = {c + 1, zt(r, c)};
      q[kInputs] = {-1, 0.0};
      pred(r, k) = svm_predict(m, q.data());
    }
    svm_free_and_destroy_model(&m);
  }
  return pred;
}

}  // namespace

int main(int argc, char** argv) {
  Eigen::Index l = 10000;
  bool warm_rows = false, have_l = false;
  std::vector<Eigen::Index> outputs;
  for (int a = 1; a < argc; ++a) {
    const std::string arg = argv[a];
    if (arg == "--quick") {
      l = 2000;
    } else if (arg == "--warm") {
      warm_rows = true;
    } else if (!have_l) {
      l = std::atol(argv[a]);
      have_l = true;
    } else {
      outputs.push_back(std::atol(argv[a]));
    }
  }
  if (outputs.empty()) outputs = {1, 2, 4};
  std::printf("# l = %ld, %d inputs, RBF gamma 0.025, C 1, eps 0.1, tol 1e-3, cache 100 MB, shrinking on\n",
              static_cast<long>(l), kInputs);
  std::printf("# test MSE on 2000 noiseless samples, per output averaged\n");
  std::printf("# ratio = libsvm / ours (> 1: ours faster), wall clock and CPU time of this process;\n");
  std::printf("# goal: the CPU-time ratio to reach (d = 1: 1, d > 1: 1.5), met or missed\n");
  std::printf("%3s %9s %9s %7s %9s %9s %7s %11s %10s %10s %10s %10s %8s\n", "d", "ours_s", "libsvm_s", "ratio",
              "ours_cpu", "lib_cpu", "cpu_rat", "goal", "ours_mse", "libsvm_mse", "ours_iter", "lib_iter", "ours_sv");
  for (const Eigen::Index d : outputs) {
    const Data train_set = make(l, d, 0.2, 1);
    const Data test_set = make(2000, d, 0.0, 2);
    TrainOptions o;
    o.C = 1.0;
    o.epsilon = 0.1;
    o.kernel = Kernel{KernelType::rbf, 0.025};
    o.smo.tolerance = 1e-3;
    o.smo.cache_mb = 100;
    TrainReport rep;
    const double c0 = cpu_seconds();
    const Model m = train(train_set.x, train_set.y, o, &rep);
    const double ours_cpu = cpu_seconds() - c0;
    const double ours_mse = (m.predict_rows(test_set.x) - test_set.y).array().square().mean();
    const Eigen::MatrixXd zx = m.standardization.apply(train_set.x), zt = m.standardization.apply(test_set.x);
    double lib_s = 0, lib_cpu = 0, obj0 = 0;
    long nsv0 = 0, lib_iter = 0;
    const Eigen::MatrixXd lp = run_libsvm(zx, train_set.y, zt, lib_s, lib_cpu, obj0, nsv0, lib_iter);
    const double lib_mse = (lp - test_set.y).array().square().mean();
    const double goal = d == 1 ? 1.0 : 1.5;
    const double cpu_ratio = lib_cpu / ours_cpu;
    char goal_text[32];
    std::snprintf(goal_text, sizeof goal_text, "%.1f %s", goal, cpu_ratio >= goal ? "met" : "missed");
    std::printf("%3ld %9.2f %9.2f %7.2f %9.2f %9.2f %7.2f %11s %10.5f %10.5f %10ld %10ld %8ld\n", static_cast<long>(d),
                rep.seconds, lib_s, lib_s / rep.seconds, ours_cpu, lib_cpu, cpu_ratio, goal_text, ours_mse, lib_mse,
                static_cast<long>(rep.iterations), lib_iter, static_cast<long>(rep.support_vectors));
    if (d == 1)
      std::printf("#   d = 1 dual objective: ours %.6f libsvm %.6f (SV %ld vs %ld), converged %d\n", rep.dual_objective,
                  obj0, static_cast<long>(rep.support_vectors), nsv0, rep.converged ? 1 : 0);
    else
      std::printf("#   converged %d, final gap %.3g, final-phase iterations %lld, Newton finishes %lld; lib_iter: all %ld "
                  "models together\n",
                  rep.converged ? 1 : 0, rep.gap, static_cast<long long>(rep.final_phase_iterations),
                  static_cast<long long>(rep.newton_finishes), static_cast<long>(d));
    if (warm_rows) {
      // Standardization fixed (raw inputs are unit variance already) so both runs see one kernel.
      TrainOptions w = o;
      w.standardize = false;
      const Eigen::Index l0 = l - l / 10;
      TrainReport small, cold, warm;
      train(train_set.x.topRows(l0), train_set.y.topRows(l0), w, &small);
      train(train_set.x, train_set.y, w, &cold);
      w.smo.initial_gamma = Eigen::MatrixXd::Zero(l, d);
      w.smo.initial_gamma.topRows(l0) = small.gamma;
      train(train_set.x, train_set.y, w, &warm);
      std::printf("#   warm start %ld -> %ld rows: cold %.2f s %lld it, warm %.2f s %lld it (converged %d %d)\n",
                  static_cast<long>(l0), static_cast<long>(l), cold.seconds, static_cast<long long>(cold.iterations),
                  warm.seconds, static_cast<long long>(warm.iterations), cold.converged ? 1 : 0, warm.converged ? 1 : 0);
    }
    std::fflush(stdout);
  }
  return 0;
}
