// `rigdrive svr train DATA -o SVRMODEL` and `rigdrive svr predict SVRMODEL DATA`: the vector-valued
// SVR on LIBSVM-format datasets (svr/libsvm_format.hpp; d > 1 targets comma-separated), so the
// solver can be held against LIBSVM or scikit-learn on the same file.
#include "command.hpp"
#include "output_path.hpp"

#include "rigdrive/svr/libsvm_format.hpp"
#include "rigdrive/svr/model_file.hpp"
#include "rigdrive/svr/train.hpp"

#include <cstdio>
#include <iostream>
#include <memory>
#include <stdexcept>
#include <string>

namespace {

using namespace rigdrive::svr;

struct TrainArgs {
  std::string data, model_out, kernel = "rbf", p = "2", solver = "smo";
  double C = 1.0, eps = 0.1, gamma = 0.0, coef0 = 0.0, tol = 1e-3, cache_mb = 100.0;
  int degree = 3;
  bool no_shrinking = false, no_standardize = false, quiet = false;
};

struct PredictArgs {
  std::string model, data, out;
};

int run_train(const TrainArgs& a) {
  rigdrive::cli::check_output(a.model_out, {a.data});
  TrainOptions o;
  o.C = a.C;
  o.epsilon = a.eps;
  o.loss_norm = parse_loss_norm(a.p);
  o.kernel = Kernel{parse_kernel_type(a.kernel), a.gamma, a.coef0, a.degree};
  o.standardize = !a.no_standardize;
  if (a.solver == "smo") {
    o.solver = DualSolver::smo;
  } else if (a.solver == "ipopt") {
    o.solver = DualSolver::ipopt;
  } else {
    throw std::invalid_argument("unknown solver '" + a.solver + "' (smo, ipopt)");
  }
  o.smo.tolerance = a.tol;
  o.smo.cache_mb = a.cache_mb;
  o.smo.shrinking = !a.no_shrinking;
  if (!a.quiet) {
    o.smo.progress_every = 10000;
    o.smo.progress = [](const SmoProgress& p) {
      std::fprintf(stderr, "  iteration %lld  gap %.3g  active %ld  SV %ld\n", static_cast<long long>(p.iterations), p.gap,
                   static_cast<long>(p.active), static_cast<long>(p.support_vectors));
      return true;
    };
  }
  const LabelledSet set = read_libsvm_file(a.data);
  TrainReport rep;
  const Model m = train(set.inputs, set.targets, o, &rep);
  save_model(a.model_out, m);
  std::printf("samples %ld  inputs %ld  outputs %ld\n", static_cast<long>(set.inputs.rows()),
              static_cast<long>(set.inputs.cols()), static_cast<long>(set.targets.cols()));
  std::printf("dual objective %.10g\n", rep.dual_objective);
  std::printf("iterations %lld", static_cast<long long>(rep.iterations));
  if (rep.newton_finishes > 0) std::printf(" (and %lld Newton finishes)", static_cast<long long>(rep.newton_finishes));
  std::printf("\n");
  std::printf("support vectors %ld (%ld at C)\n", static_cast<long>(rep.support_vectors),
              static_cast<long>(rep.bounded_support_vectors));
  std::printf("gap %.3g (tolerance %.3g) %s\n", rep.gap, a.tol, rep.converged ? "converged" : "NOT CONVERGED");
  std::printf("time %.3f s\n", rep.seconds);
  std::printf("model written to %s\n", a.model_out.c_str());
  return rep.converged ? 0 : 3;
}

int run_predict(const PredictArgs& a) {
  if (!a.out.empty()) rigdrive::cli::check_output(a.out, {a.model, a.data});
  const Model m = load_model(a.model);
  const LabelledSet set = read_libsvm_file(a.data, m.n_inputs());
  const Eigen::MatrixXd y = m.predict_rows(set.inputs);
  std::FILE* out = stdout;
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> file(nullptr, std::fclose);
  if (!a.out.empty()) {
    file.reset(std::fopen(a.out.c_str(), "w"));
    if (!file) throw std::runtime_error("cannot write '" + a.out + "'");
    out = file.get();
  }
  for (Eigen::Index r = 0; r < y.rows(); ++r) {
    for (Eigen::Index k = 0; k < y.cols(); ++k) std::fprintf(out, "%s%.10g", k ? "," : "", y(r, k));
    std::fputc('\n', out);
  }
  if (set.targets.cols() == y.cols()) {
    std::fprintf(stderr, "mean squared error against the file's targets:");
    for (Eigen::Index k = 0; k < y.cols(); ++k)
      std::fprintf(stderr, " %.6g", (y.col(k) - set.targets.col(k)).squaredNorm() / static_cast<double>(y.rows()));
    std::fputc('\n', stderr);
  } else {
    std::fprintf(stderr, "note: the file has %ld targets per line, the model %ld outputs; no error computed\n",
                 static_cast<long>(set.targets.cols()), static_cast<long>(y.cols()));
  }
  return 0;
}

rigdrive::cli::Runner setup_svr(CLI::App& sub) {
  sub.require_subcommand(1);
  auto targs = std::make_shared<TrainArgs>();
  auto pargs = std::make_shared<PredictArgs>();
  CLI::App* t = sub.add_subcommand("train", "fit a vector-valued SVR to a LIBSVM-format dataset");
  t->add_option("data", targs->data, "dataset (LIBSVM format; d > 1 targets comma-separated)")->required();
  t->add_option("-o,--output", targs->model_out, "model file to write")->required();
  t->add_option("--C", targs->C, "box constraint C > 0")->capture_default_str();
  t->add_option("--eps", targs->eps, "insensitive zone eps >= 0")->capture_default_str();
  t->add_option("--p", targs->p, "loss norm: 1, 2 or inf")->capture_default_str();
  t->add_option("--kernel", targs->kernel, "rbf, polynomial or linear")->capture_default_str();
  t->add_option("--gamma", targs->gamma, "kernel gamma; 0 = 1/inputs")->capture_default_str();
  t->add_option("--coef0", targs->coef0, "polynomial coef0")->capture_default_str();
  t->add_option("--degree", targs->degree, "polynomial degree")->capture_default_str();
  t->add_option("--tol", targs->tol, "stopping tolerance on the optimality gap")->capture_default_str();
  t->add_option("--cache", targs->cache_mb, "kernel cache size in MB")->capture_default_str();
  t->add_option("--solver", targs->solver, "smo, or ipopt (reference; small sets only)")->capture_default_str();
  t->add_flag("--no-shrinking", targs->no_shrinking, "turn shrinking off");
  t->add_flag("--no-standardize", targs->no_standardize, "use the inputs as they are");
  t->add_flag("-q,--quiet", targs->quiet, "no progress lines");
  CLI::App* p = sub.add_subcommand("predict", "evaluate a model on a LIBSVM-format dataset");
  p->add_option("model", pargs->model, "model file from `rigdrive svr train`")->required();
  p->add_option("data", pargs->data, "dataset (LIBSVM format)")->required();
  p->add_option("-o,--output", pargs->out, "write predictions here instead of stdout");
  return [t, targs, pargs]() { return t->parsed() ? run_train(*targs) : run_predict(*pargs); };
}

}  // namespace

RIGDRIVE_SUBCOMMAND("svr", "vector-valued support vector regression on LIBSVM-format data", setup_svr);
