// rigdrive model show MODEL [--csv]: what an inverse model file holds. Without --csv a summary
// and one line per response-to-drive path (peak tap, its lag, acausal share of the energy); with
// --csv every tap, one row per lag, for a spreadsheet or a plot.

#include "command.hpp"

#include "rigdrive/sysid/model_file.hpp"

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

rigdrive::cli::Runner setup_model(CLI::App& app) {
  auto args = std::make_shared<ModelArgs>();
  app.require_subcommand(1);
  CLI::App* show = app.add_subcommand("show", "Print a model file's summary, or all its taps with --csv");
  show->add_option("MODEL", args->path, "model file written by rigdrive sysid")->required();
  show->add_flag("--csv", args->csv, "print every tap as CSV (lag, time, one column per drive<-response path)");
  return [args] {
    const auto f = rigdrive::sysid::read_model_file(args->path);
    if (args->csv) {
      print_csv(f);
    } else {
      print_summary(args->path, f);
    }
    return 0;
  };
}

}  // namespace

RIGDRIVE_SUBCOMMAND("model", "Inspect inverse model files (model show MODEL [--csv])", setup_model);
