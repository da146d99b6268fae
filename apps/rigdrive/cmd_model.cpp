// rigdrive model show MODEL [--csv]: what an inverse model file holds. Without --csv a summary
// and one line per response-to-drive path (peak tap, its lag, acausal share of the energy), and
// for a composite model (control/composite_file.hpp) its nonlinear part psi: window, kernel,
// support vectors and the fit it was trained to; with --csv every tap of Hinv, one row per lag,
// for a spreadsheet or a plot.

#include "command.hpp"

#include "rigdrive/control/composite_file.hpp"
#include "rigdrive/svr/norm.hpp"

#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

namespace {

struct ModelArgs {
  std::string path;
  bool csv = false;
};

void print_csv(const rigdrive::sysid::ModelFile& f) {
  const auto& m = f.model;
  std::printf("lag,time_s");
  for (Eigen::Index c = 0; c < m.drives(); ++c) {
    for (Eigen::Index j = 0; j < m.responses(); ++j) {
      std::printf(",%s<-%s", m.drive_channels()[static_cast<std::size_t>(c)].name.c_str(),
                  m.response_channels()[static_cast<std::size_t>(j)].name.c_str());
    }
  }
  std::printf("\n");
  for (int k = m.kmin(); k <= m.kmax(); ++k) {
    std::printf("%d,%.9g", k, k / m.sample_rate());
    for (Eigen::Index c = 0; c < m.drives(); ++c) {
      for (Eigen::Index j = 0; j < m.responses(); ++j) std::printf(",%.17g", m.tap(k)(c, j));
    }
    std::printf("\n");
  }
}

void print_summary(const std::string& path, const rigdrive::sysid::ModelFile& f) {
  const auto& m = f.model;
  std::printf("%s: rigdrive.inverse_fir version %d (%s)\n", path.c_str(), f.format_version, f.created_by.c_str());
  std::printf("%ld drives x %ld responses, lags %d..%d (%d taps, %.4g s .. %.4g s), %g Hz\n",
              static_cast<long>(m.drives()), static_cast<long>(m.responses()), m.kmin(), m.kmax(), m.taps(),
              m.kmin() / m.sample_rate(), m.kmax() / m.sample_rate(), m.sample_rate());
  std::printf("regularizer: %s, gamma = %g%s; fitted on %ld samples, held out %ld\n",
              f.regularizer.empty() ? "?" : f.regularizer.c_str(), f.gamma, f.gamma_from_gcv ? " (GCV)" : "",
              static_cast<long>(f.train_samples), static_cast<long>(f.holdout_samples));
  std::printf("\n%-16s %-16s %14s %8s %10s", "drive", "response", "peak tap", "at lag", "acausal");
  if (f.train_mse.size() == m.drives()) std::printf(" %14s", "train MSE");
  if (f.holdout_mse.size() == m.drives()) std::printf(" %14s", "held-out MSE");
  std::printf("\n");
  for (Eigen::Index c = 0; c < m.drives(); ++c) {
    for (Eigen::Index j = 0; j < m.responses(); ++j) {
      const Eigen::VectorXd h = m.impulse_response(c, j);
      Eigen::Index peak = 0;
      h.cwiseAbs().maxCoeff(&peak);
      double acausal = 0.0;
      for (int p = 0; p < m.taps() && m.kmin() + p < 0; ++p) acausal += h[p] * h[p];
      const double total = h.squaredNorm();
      std::printf("%-16s %-16s %14.6g %8d %9.1f%%", m.drive_channels()[static_cast<std::size_t>(c)].name.c_str(),
                  m.response_channels()[static_cast<std::size_t>(j)].name.c_str(), h[peak],
                  m.kmin() + static_cast<int>(peak), total > 0.0 ? 100.0 * acausal / total : 0.0);
      if (j == 0 && f.train_mse.size() == m.drives()) std::printf(" %14.6g", f.train_mse[c]);
      if (j == 0 && f.holdout_mse.size() == m.drives()) std::printf(" %14.6g", f.holdout_mse[c]);
      std::printf("\n");
    }
  }
}

void print_psi(const rigdrive::control::CompositeModelFile& f) {
  const auto& m = f.linear.model;
  if (!f.psi) {
    std::printf("\npsi: none (a linear inverse model; `rigdrive train` adds the nonlinear part)\n");
    return;
  }
  const auto& psi = *f.psi;
  const auto& svr = psi.model;
  std::printf("\npsi: rigdrive.composite_psi version %d, window %s (%ld inputs)\n", f.psi_format_version,
              psi.window.describe().c_str(), static_cast<long>(svr.n_inputs()));
  std::printf("kernel %s, gamma = %g", std::string(rigdrive::svr::to_string(svr.kernel.type)).c_str(), svr.kernel.gamma);
  if (svr.kernel.type == rigdrive::svr::KernelType::polynomial) std::printf(", coef0 = %g, degree %d", svr.kernel.coef0, svr.kernel.degree);
  std::printf("; p = %s, C = %g, eps = %g; %ld support vectors\n", std::string(rigdrive::svr::to_string(svr.loss_norm)).c_str(),
              svr.C, svr.epsilon, static_cast<long>(svr.n_support_vectors()));
  const auto& fit = f.psi_fit;
  if (!fit.record.empty()) std::printf("trained on %s: %ld points from samples 0..%ld, held out %ld\n", fit.record.c_str(),
                                       static_cast<long>(fit.points), static_cast<long>(fit.train_samples - 1),
                                       static_cast<long>(fit.holdout_samples));
  if (fit.iterations > 0) std::printf("dual objective %.10g, %lld iterations, gap %.3g%s, %.2f s\n", fit.dual_objective,
                                      static_cast<long long>(fit.iterations), fit.gap, fit.converged ? "" : " (not converged)", fit.seconds);
  const bool train = fit.linear_train_rms.size() == m.drives() && fit.composite_train_rms.size() == m.drives();
  const bool held = fit.linear_holdout_rms.size() == m.drives() && fit.composite_holdout_rms.size() == m.drives();
  std::printf("\n%-16s %14s", "drive", "target scale");
  if (train) std::printf(" %14s %14s", "train linear", "train compos.");
  if (held) std::printf(" %14s %14s", "held linear", "held compos.");
  std::printf("\n");
  for (Eigen::Index c = 0; c < m.drives(); ++c) {
    std::printf("%-16s %14.6g", m.drive_channels()[static_cast<std::size_t>(c)].name.c_str(), psi.target_scale[c]);
    if (train) std::printf(" %14.6g %14.6g", fit.linear_train_rms[c], fit.composite_train_rms[c]);
    if (held) std::printf(" %14.6g %14.6g", fit.linear_holdout_rms[c], fit.composite_holdout_rms[c]);
    std::printf("\n");
  }
  if (train || held) std::printf("(RMS of the drive residual left by the linear part alone and by the composite model)\n");
}

rigdrive::cli::Runner setup_model(CLI::App& app) {
  auto args = std::make_shared<ModelArgs>();
  app.require_subcommand(1);
  CLI::App* show = app.add_subcommand("show", "Print a model file's summary (Hinv, and psi for a composite model), or all of Hinv's taps with --csv");
  show->add_option("MODEL", args->path, "model file written by rigdrive sysid or rigdrive train")->required();
  show->add_flag("--csv", args->csv, "print every tap as CSV (lag, time, one column per drive<-response path)");
  return [args] {
    const auto f = rigdrive::control::read_composite_file(args->path);
    if (args->csv) {
      print_csv(f.linear);
    } else {
      print_summary(args->path, f.linear);
      print_psi(f);
    }
    return 0;
  };
}

}  // namespace

RIGDRIVE_SUBCOMMAND("model", "Inspect inverse model files (model show MODEL [--csv])", setup_model);
