#pragma once
// Training a vector-valued SVR: standardize the inputs, solve the dual (SMO by default, the Ipopt
// reference solver for small sets on request) and keep the support vectors.

#include "rigdrive/svr/model.hpp"
#include "rigdrive/svr/smo.hpp"

#include <Eigen/Core>

#include <cstdint>

namespace rigdrive::svr {

enum class DualSolver { smo, ipopt };

struct TrainOptions {
  double C = 1.0;
  double epsilon = 0.1;
  LossNorm loss_norm = LossNorm::two;
  Kernel kernel;               // gamma <= 0: 1 / n_inputs
  bool standardize = true;     // learn per-input mean and scale (part of the model)
  DualSolver solver = DualSolver::smo;
  SmoOptions smo;              // tolerance, cache, shrinking, warm start, progress
};

struct TrainReport {
  double dual_objective = 0;   // minimized form F (LIBSVM's obj for d = 1)
  double gap = 0;
  std::int64_t iterations = 0;
  std::int64_t final_phase_iterations = 0;  // SMO, d > 1: the bias-steered final phase's share
  std::int64_t newton_finishes = 0;         // SMO, p = 2, d > 1: where its pair steps crawled
  bool converged = false;
  std::int64_t kernel_rows = 0;             // SMO: kernel rows computed (cache misses)
  Eigen::Index support_vectors = 0;
  Eigen::Index bounded_support_vectors = 0;
  double seconds = 0;
  Eigen::MatrixXd gamma;       // l x d, the full dual solution (a warm start for a grown set)
};

// inputs: samples x n_inputs, targets: samples x d. Throws std::invalid_argument on bad input.
Model train(const Eigen::Ref<const Eigen::MatrixXd>& inputs, const Eigen::Ref<const Eigen::MatrixXd>& targets,
            const TrainOptions& options, TrainReport* report = nullptr);

}  // namespace rigdrive::svr
