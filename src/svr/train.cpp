#include "rigdrive/svr/train.hpp"

#include "rigdrive/svr/ipopt_solver.hpp"

#include <chrono>
#include <stdexcept>

namespace rigdrive::svr {

Model train(const Eigen::Ref<const Eigen::MatrixXd>& inputs, const Eigen::Ref<const Eigen::MatrixXd>& targets,
            const TrainOptions& options, TrainReport* report) {
  const auto start = std::chrono::steady_clock::now();
  DualProblem problem;
  problem.targets = targets;
  problem.C = options.C;
  problem.epsilon = options.epsilon;
  problem.loss_norm = options.loss_norm;
  problem.inputs = inputs;
  problem.validate();  // before standardizing, so NaN/Inf are reported on the raw data
  Model model;
  model.standardization = options.standardize ? Standardization::fit(inputs) : Standardization::identity(inputs.cols());
  problem.inputs = model.standardization.apply(inputs);
  problem.kernel = options.kernel.resolved(inputs.cols());

  Eigen::MatrixXd gamma;
  TrainReport r;
  if (options.solver == DualSolver::ipopt) {
    const IpoptResult s = solve_ipopt(problem, 1e-10);
    gamma = s.gamma;
    r.dual_objective = s.dual_objective;
    r.converged = s.converged;
    model.bias = s.bias;
    // An interior point leaves tiny nonzero rows where the solution has zeros; they carry no
    // weight worth keeping as support vectors.
    for (Eigen::Index i = 0; i < gamma.rows(); ++i)
      if (dual_norm(gamma.row(i).eval().data(), gamma.cols(), options.loss_norm) < 1e-8 * options.C) gamma.row(i).setZero();
  } else {
    const SmoResult s = solve_smo(problem, options.smo);
    gamma = s.gamma;
    model.bias = s.bias;
    r.dual_objective = s.dual_objective;
    r.gap = s.gap;
    r.iterations = s.iterations;
    r.final_phase_iterations = s.final_phase_iterations;
    r.newton_finishes = s.newton_finishes;
    r.converged = s.converged;
    r.kernel_rows = s.kernel_rows;
  }
  model.kernel = problem.kernel;
  model.loss_norm = options.loss_norm;
  model.C = options.C;
  model.epsilon = options.epsilon;
  const Eigen::Index d = targets.cols();
  Eigen::Index nsv = 0;
  for (Eigen::Index i = 0; i < gamma.rows(); ++i) nsv += dual_norm(gamma.row(i).eval().data(), d, options.loss_norm) > 0;
  model.support_vectors.resize(nsv, inputs.cols());
  model.coefficients.resize(nsv, d);
  Eigen::Index row = 0;
  for (Eigen::Index i = 0; i < gamma.rows(); ++i) {
    const Eigen::RowVectorXd gi = gamma.row(i);
    const double nrm = dual_norm(gi.data(), d, options.loss_norm);
    if (nrm == 0) continue;
    model.support_vectors.row(row) = problem.inputs.row(i);
    model.coefficients.row(row) = gi;
    r.bounded_support_vectors += nrm >= options.C * (1 - 1e-12);
    ++row;
  }
  r.support_vectors = nsv;
  r.gamma = std::move(gamma);
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (report) *report = std::move(r);
  return model;
}

}  // namespace rigdrive::svr
