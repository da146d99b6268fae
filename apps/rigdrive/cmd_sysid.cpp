// rigdrive sysid --drive N.drv --response R.rsp --kmin K --kmax K [--reg KIND ...] [--gamma G|auto]
//                [--holdout F] [--method fir|frf [--segment L --inversion svd|tikhonov]] -o MODEL
// Identifies the linear inverse model from a noise run (paper: LEAST SQUARES and REGULARIZED
// LEAST SQUARES), prints the fit table and writes the model file (MAT v5, model_file.hpp).
// Nothing is written when anything is wrong with the input.

#include "command.hpp"
#include "history_file.hpp"
#include "output_path.hpp"

#include "rigdrive/signal/metrics.hpp"
#include "rigdrive/sysid/coherence.hpp"
#include "rigdrive/sysid/frf.hpp"
#include "rigdrive/sysid/identify.hpp"
#include "rigdrive/sysid/model_file.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <stdexcept>
#include <string>

namespace {

struct SysidArgs {
  std::string drive, response, out;
  int kmin = 0, kmax = 0;
  std::string reg = "none";
  std::string gamma = "0";
  double mu = 0.1, ks = 400.0, kc = 0.0, f_low = 0.0, f_up = 0.0, a = 1.0, b = 1.0;
  double holdout = 0.2;
  std::string method = "fir";
  // --method frf
  long segment = 1024;
  double overlap = 0.5;
  std::string inversion = "svd";
  double svd_tol = 1e-3, tikhonov = 1e-3;
  // coherence report
  double coherence_threshold = 0.8, coherence_f_low = 0.1, coherence_f_high = 0.0;
};

rigdrive::signal::TimeHistory read_history(const std::string& path) {
  return rigdrive::cli::read_history_file("sysid", path);
}

// The noise run's multiple coherence over the FRF baseline's Welch segments, and the bands where
// it falls below the threshold: there the inverse is poor and an iteration diverges.
void print_coherence(const SysidArgs& a, const rigdrive::signal::TimeHistory& drive,
                     const rigdrive::signal::TimeHistory& response, const rigdrive::sysid::FrfEstimate* given) {
  using namespace rigdrive::sysid;
  FrfEstimate computed;
  if (!given) {
    FrfOptions o;
    o.segment_length = std::min<Eigen::Index>(a.segment, drive.samples());
    o.overlap = a.overlap;
    computed = estimate_h1(drive, response, o);
    given = &computed;
  }
  const double f_hi = a.coherence_f_high > 0.0 ? a.coherence_f_high : drive.sample_rate() / 2.0;
  const auto bands = low_coherence_bands(*given, a.coherence_threshold, a.coherence_f_low, f_hi);
  std::printf("coherence: multiple coherence of each response with the drives (Welch, %ld segments), below %g in %g-%g Hz:\n",
              static_cast<long>(given->segments), a.coherence_threshold, a.coherence_f_low, f_hi);
  for (Eigen::Index j = 0; j < response.channels(); ++j) {
    std::string list;
    for (const auto& b : bands) {
      if (b.response != j) continue;
      char buf[96];
      std::snprintf(buf, sizeof buf, "%s%.4g-%.4g Hz (min %.2f)", list.empty() ? "" : ", ", b.f_low_hz, b.f_high_hz, b.minimum);
      list += buf;
    }
    std::printf("  %-20s %s\n", response.info(j).name.c_str(), list.empty() ? "none" : list.c_str());
  }
  std::printf("\n");
}

void print_fit(const rigdrive::sysid::Identification& id, const rigdrive::signal::TimeHistory& drive) {
  const auto& f = id.fit;
  const auto& m = id.model;
  std::printf("inverse FIR: %ld drives x %ld responses, lags %d..%d (%d taps), %g Hz\n", static_cast<long>(m.drives()),
              static_cast<long>(m.responses()), m.kmin(), m.kmax(), m.taps(), m.sample_rate());
  std::printf("regularizer: %s, gamma = %g%s\n", f.regularizer.c_str(), f.gamma,
              f.gamma_from_gcv ? " (generalized cross-validation)" : "");
  if (f.gamma_from_gcv) std::printf("GCV score %.6g, effective parameters %.1f per drive\n", f.gcv_score, f.effective_parameters);
  std::printf("normal equations %.3f s, solve %.3f s, reciprocal condition %.3g\n", f.seconds_normal_equations,
              f.seconds_solve, f.reciprocal_condition);
  std::printf("fitted on samples 0..%ld, held out %ld\n\n", static_cast<long>(f.train_samples - 1),
              static_cast<long>(f.holdout_samples));
  const bool held = f.holdout_samples > 0;
  std::printf("%-20s %-8s %14s %10s", "drive channel", "unit", "train MSE", "ratio");
  if (held) std::printf(" %14s %10s", "held-out MSE", "ratio");
  std::printf("\n");
  for (Eigen::Index c = 0; c < m.drives(); ++c) {
    std::printf("%-20s %-8s %14.6g %10.4f", drive.info(c).name.c_str(), drive.info(c).unit.c_str(), f.train_mse[c],
                f.train_error_ratio[c]);
    if (held) std::printf(" %14.6g %10.4f", f.holdout_mse[c], f.holdout_error_ratio[c]);
    std::printf("\n");
  }
  std::printf("%-20s %-8s %14.6g %10.4f", "average", "", f.train_mse.mean(), f.train_error_ratio.mean());
  if (held) std::printf(" %14.6g %10.4f", f.holdout_mse.mean(), f.holdout_error_ratio.mean());
  std::printf("\n(MSE in drive unit^2; ratio = RMS(error) / RMS(drive))\n");
}

// The classical baseline: H1 by Welch on the training part, pseudo-inverse per line, to FIR.
int run_frf(const SysidArgs& a, const rigdrive::signal::TimeHistory& drive,
            const rigdrive::signal::TimeHistory& response) {
  using namespace rigdrive::sysid;
  if (a.reg != "none" || a.gamma != "0") throw std::invalid_argument("--reg/--gamma apply to --method fir only");
  if (!(a.holdout >= 0.0 && a.holdout < 0.9)) throw std::invalid_argument("--holdout must lie in [0, 0.9)");
  FrfOptions o;
  o.segment_length = a.segment;
  o.overlap = a.overlap;
  o.kmin = a.kmin;
  o.kmax = a.kmax;
  if (a.inversion == "svd") {
    o.inversion = FrfInversion::TruncatedSvd;
  } else if (a.inversion == "tikhonov") {
    o.inversion = FrfInversion::Tikhonov;
  } else {
    throw std::invalid_argument("--inversion must be svd or tikhonov, got '" + a.inversion + "'");
  }
  o.svd_relative_tolerance = a.svd_tol;
  o.tikhonov_lambda = a.tikhonov;
  const Eigen::Index l = drive.samples();
  const auto train = l - static_cast<Eigen::Index>(std::floor(a.holdout * static_cast<double>(l)));
  if (response.samples() != l) throw std::invalid_argument("drive and response lengths differ");
  const auto d_train = drive.segment(0, train), r_train = response.segment(0, train);
  const FrfEstimate frf = estimate_h1(d_train, r_train, o);
  InverseFir model = frf_inverse_fir(d_train, r_train, o);
  std::printf("FRF inverse (H1, %ld Welch segments of %ld, %s), lags %d..%d, %g Hz\n", static_cast<long>(frf.segments),
              static_cast<long>(o.segment_length), a.inversion.c_str(), model.kmin(), model.kmax(), model.sample_rate());
  for (Eigen::Index j = 0; j < response.channels(); ++j) {
    std::printf("  mean coherence of %-16s %.4f\n", response.info(j).name.c_str(), frf.coherence.col(j).mean());
  }
  print_coherence(a, d_train, r_train, &frf);
  FitReport fit;
  fit.regularizer = "frf-" + a.inversion;
  fit.train_samples = train;
  fit.holdout_samples = l - train;
  const Eigen::MatrixXd pred = model.apply(response.data());
  const auto rows = Eigen::seqN(0, train);
  fit.train_mse = rigdrive::signal::mean_squared_error(drive.data()(rows, Eigen::all), pred(rows, Eigen::all));
  std::printf("%-20s %14s %14s\n", "drive channel", "train MSE", "held-out MSE");
  if (l > train) {
    const auto held = Eigen::seqN(train, l - train);
    fit.holdout_mse = rigdrive::signal::mean_squared_error(drive.data()(held, Eigen::all), pred(held, Eigen::all));
  }
  for (Eigen::Index c = 0; c < drive.channels(); ++c) {
    std::printf("%-20s %14.6g %14.6g\n", drive.info(c).name.c_str(), fit.train_mse[c],
                fit.holdout_mse.size() ? fit.holdout_mse[c] : 0.0);
  }
  write_model_file(a.out, model, &fit);
  std::printf("wrote %s\n", a.out.c_str());
  return 0;
}

int run_sysid(const SysidArgs& a) {
  rigdrive::cli::check_output(a.out, {a.drive, a.response});
  using namespace rigdrive::sysid;
  if (a.method == "frf") {
    const auto drive = read_history(a.drive);
    const auto response = read_history(a.response);
    return run_frf(a, drive, response);
  }
  if (a.method != "fir") throw std::invalid_argument("--method must be fir or frf, got '" + a.method + "'");
  IdentifyOptions o;
  o.kmin = a.kmin;
  o.kmax = a.kmax;
  o.regularizer.kind = parse_regularizer_kind(a.reg);
  o.regularizer.mu = a.mu;
  o.regularizer.settle_lag_ks = a.ks;
  o.regularizer.time_constant_kc = a.kc;
  o.regularizer.f_low_hz = a.f_low;
  o.regularizer.f_up_hz = a.f_up;
  o.regularizer.weight_decay_a = a.a;
  o.regularizer.weight_band_b = a.b;
  o.holdout_fraction = a.holdout;
  if (a.gamma == "auto") {
    o.auto_gamma = true;
  } else {
    std::size_t used = 0;
    try {
      o.gamma = std::stod(a.gamma, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != a.gamma.size()) throw std::invalid_argument("--gamma must be a number or 'auto', got '" + a.gamma + "'");
  }
  const auto drive = read_history(a.drive);
  const auto response = read_history(a.response);
  std::printf("drive    %s: %ld channels, %ld samples at %g Hz\n", a.drive.c_str(), static_cast<long>(drive.channels()),
              static_cast<long>(drive.samples()), drive.sample_rate());
  std::printf("response %s: %ld channels, %ld samples at %g Hz\n", a.response.c_str(),
              static_cast<long>(response.channels()), static_cast<long>(response.samples()), response.sample_rate());
  const Identification id = identify_inverse_fir(drive, response, o);
  const Eigen::Index train = id.fit.train_samples;
  print_coherence(a, drive.segment(0, train), response.segment(0, train), nullptr);
  print_fit(id, drive);
  write_model_file(a.out, id.model, &id.fit);
  std::printf("wrote %s\n", a.out.c_str());
  return 0;
}

rigdrive::cli::Runner setup_sysid(CLI::App& app) {
  auto args = std::make_shared<SysidArgs>();
  app.add_option("--drive", args->drive, "noise drive played (RPC III .drv, or .csv)")->required();
  app.add_option("--response", args->response, "response recorded (RPC III .rsp, or .csv)")->required();
  app.add_option("--kmin", args->kmin, "first lag (negative: acausal taps)")->required()->allow_extra_args(false);
  app.add_option("--kmax", args->kmax, "last lag")->required();
  app.add_option("-o,--output", args->out, "model file to write (MAT v5)")->required();
  app.add_option("--reg", args->reg, "regularizer: none, ridge, decay, band, combined")->capture_default_str();
  app.add_option("--gamma", args->gamma, "regularization weight on the normalized problem, or 'auto' (GCV)")
      ->capture_default_str();
  app.add_option("--mu", args->mu, "decay: |h(k_s)| = mu |h(0)|")->capture_default_str();
  app.add_option("--ks", args->ks, "decay: settling lag k_s in samples")->capture_default_str();
  app.add_option("--kc", args->kc, "decay: time constant k_c in samples (overrides mu, k_s)");
  app.add_option("--f-low", args->f_low, "band: lower pass-band edge in Hz")->capture_default_str();
  app.add_option("--f-up", args->f_up, "band: upper pass-band edge in Hz");
  app.add_option("--a", args->a, "combined: weight of the decay preference")->capture_default_str();
  app.add_option("--b", args->b, "combined: weight of the band preference")->capture_default_str();
  app.add_option("--holdout", args->holdout, "fraction of the record, at its end, held out for the fit report")
      ->capture_default_str();
  app.add_option("--method", args->method, "fir (time-domain least squares) or frf (classical H1 + pseudo-inverse)")
      ->capture_default_str();
  app.add_option("--segment", args->segment, "frf: Welch segment length in samples")->capture_default_str();
  app.add_option("--overlap", args->overlap, "frf: Welch overlap fraction")->capture_default_str();
  app.add_option("--inversion", args->inversion, "frf: svd (truncated) or tikhonov")->capture_default_str();
  app.add_option("--svd-tol", args->svd_tol, "frf: singular values below this share of the largest are dropped")
      ->capture_default_str();
  app.add_option("--tikhonov", args->tikhonov, "frf: Tikhonov lambda relative to sigma_max^2")->capture_default_str();
  app.add_option("--coherence-threshold", args->coherence_threshold,
                 "print the bands where a response's multiple coherence falls below this")
      ->capture_default_str();
  app.add_option("--coherence-low", args->coherence_f_low, "lowest frequency of the coherence report, Hz")
      ->capture_default_str();
  app.add_option("--coherence-high", args->coherence_f_high, "highest frequency of the coherence report, Hz (0: Nyquist)")
      ->capture_default_str();
  return [args] { return run_sysid(*args); };
}

}  // namespace

RIGDRIVE_SUBCOMMAND("sysid", "Identify the linear inverse model (acausal MIMO FIR) from a noise run", setup_sysid);
