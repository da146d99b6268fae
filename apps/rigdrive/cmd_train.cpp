// rigdrive train --model MODEL --drive N.drv --response R.rsp [--window FIRST:LAST:STRIDE] [--points N]
//                [--holdout F] [--C --eps --p --kernel --gamma --coef0 --degree --tol --cache ...] -o MODEL
// Fits the nonlinear part psi of the composite inverse model (paper: COMPOSITE MODELING, D_0) on
// the drive residual the model's linear part leaves on one record, n - Hinv * r, with psi's own
// regressor window, and writes the composite model file (control/composite_file.hpp). MODEL is
// a plain inverse model from `rigdrive sysid` or a composite one (its psi is replaced). The fit
// that matters is printed: the RMS drive residual of the linear part alone vs the composite
// model, on the training part of the record and on its held-out end. Every input is checked
// before the training starts, and -o is written atomically: nothing half-written, ever.

#include "command.hpp"
#include "output_path.hpp"

#include "rigdrive/control/composite_file.hpp"
#include "rigdrive/io/csv.hpp"
#include "rigdrive/io/rpc3.hpp"
#include "rigdrive/svr/norm.hpp"

#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

using rigdrive::signal::TimeHistory;

struct TrainArgs {
  std::string model, drive, response, out;
  std::string window = "-8:8:2", kernel = "rbf", p = "2", solver = "smo";
  long long points = 2000;
  double holdout = 0.2;
  double C = 1.0, eps = 0.1, gamma = 0.0, coef0 = 0.0, tol = 1e-3, cache_mb = 100.0;
  int degree = 3;
  bool no_shrinking = false, quiet = false;
};

[[noreturn]] void bad(const std::string& what) { throw std::invalid_argument(what); }

std::string num(double x) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", x);
  return text;
}

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

// "FIRST:LAST:STRIDE" in samples, e.g. "-8:8:2": lags -8, -6, ..., 8.
rigdrive::control::RegressorWindow parse_window(const std::string& text) {
  const std::string usage = "--window '" + text + "': ";
  std::vector<int> parts;
  std::size_t start = 0;
  while (true) {
    const std::size_t colon = text.find(':', start);
    const std::string piece = text.substr(start, colon == std::string::npos ? std::string::npos : colon - start);
    int value = 0;
    const auto [end, ec] = std::from_chars(piece.data(), piece.data() + piece.size(), value);
    if (piece.empty() || ec != std::errc() || end != piece.data() + piece.size()) {
      bad(usage + "must be FIRST:LAST:STRIDE, three whole numbers of samples (e.g. -8:8:2)");
    }
    parts.push_back(value);
    if (colon == std::string::npos) break;
    start = colon + 1;
  }
  if (parts.size() != 3) bad(usage + "must be FIRST:LAST:STRIDE, three whole numbers of samples (e.g. -8:8:2)");
  if (parts[2] < 1) bad(usage + "the stride must be >= 1, got " + std::to_string(parts[2]));
  if (parts[1] < parts[0]) {
    bad(usage + "the last lag " + std::to_string(parts[1]) + " is below the first " + std::to_string(parts[0]) +
        ": the window is empty");
  }
  rigdrive::control::RegressorWindow w{parts[0], parts[1], parts[2]};
  try {
    rigdrive::control::validate(w);
  } catch (const std::invalid_argument& e) {
    bad(usage + e.what());
  }
  return w;
}

// Every option checked before any file is read, so a typo costs nothing.
rigdrive::control::NonlinearOptions training_options(const TrainArgs& a) {
  using namespace rigdrive::svr;
  if (!(std::isfinite(a.C) && a.C > 0.0)) bad("--C must be a finite number > 0, got " + num(a.C));
  if (!(std::isfinite(a.eps) && a.eps >= 0.0)) bad("--eps must be a finite number >= 0, got " + num(a.eps));
  if (!(std::isfinite(a.tol) && a.tol > 0.0)) bad("--tol must be > 0, got " + num(a.tol));
  if (!(std::isfinite(a.cache_mb) && a.cache_mb > 0.0)) bad("--cache must be > 0 MB, got " + num(a.cache_mb));
  if (!(a.holdout >= 0.0 && a.holdout < 0.9)) bad("--holdout must lie in [0, 0.9), got " + num(a.holdout));
  if (a.points < 10 || a.points > 10'000'000) bad("--points must be 10 .. 10000000, got " + std::to_string(a.points));
  if (!std::isfinite(a.gamma) || a.gamma < 0.0) bad("--gamma must be >= 0 (0: 1 / inputs), got " + num(a.gamma));
  rigdrive::control::NonlinearOptions o;
  o.window = parse_window(a.window);
  try {
    o.svr.loss_norm = parse_loss_norm(a.p);
  } catch (const std::invalid_argument& e) {
    bad(std::string("--p: ") + e.what());
  }
  try {
    o.svr.kernel = Kernel{parse_kernel_type(a.kernel), a.gamma, a.coef0, a.degree};
    o.svr.kernel.resolved(o.window.inputs(1));  // degree and finiteness, before the files are read
  } catch (const std::invalid_argument& e) {
    bad(std::string("--kernel: ") + e.what());
  }
  if (a.solver == "smo") {
    o.svr.solver = DualSolver::smo;
  } else if (a.solver == "ipopt") {
    o.svr.solver = DualSolver::ipopt;
  } else {
    bad("--solver: unknown solver '" + a.solver + "' (smo, ipopt)");
  }
  o.svr.C = a.C;
  o.svr.epsilon = a.eps;
  o.svr.smo.tolerance = a.tol;
  o.smo_tolerance = 0;          // --tol and --cache as given, not psi's defaults
  o.whole_kernel_cache_mb = 0;
  o.svr.smo.cache_mb = a.cache_mb;
  o.svr.smo.shrinking = !a.no_shrinking;
  // The identification record keeps max_points / 2 points (control::TrainingSet's D_0 policy).
  o.points_per_record = static_cast<Eigen::Index>(a.points);
  o.max_points = 2 * o.points_per_record;
  return o;
}

TimeHistory read_history(const std::string& option, const std::string& path) {
  TimeHistory h;
  if (ends_with(path, ".csv") || ends_with(path, ".CSV")) {
    h = rigdrive::io::read_csv(path);
  } else {
    auto file = rigdrive::io::read_rpc3(path);
    for (const auto& w : file.warnings) std::cerr << "rigdrive train: warning: " << path << ": " << w << "\n";
    h = std::move(file.history);
  }
  for (Eigen::Index c = 0; c < h.channels(); ++c) {
    for (Eigen::Index k = 0; k < h.samples(); ++k) {
      if (!std::isfinite(h.data()(k, c))) {
        bad(option + " " + path + ": channel " + h.info(c).name + " holds a non-finite value at sample " + std::to_string(k));
      }
    }
  }
  return h;
}

void check_against_model(const rigdrive::sysid::InverseFir& m, const TrainArgs& a, const TimeHistory& drive,
                         const TimeHistory& response) {
  const std::string& model_path = a.model;
  const auto rate_differs = [](double x, double y) { return std::abs(x - y) > 1e-9 * std::abs(y); };
  if (drive.channels() != m.drives()) {
    bad("--drive " + a.drive + ": " + std::to_string(drive.channels()) + " channels, the model " + model_path + " has " +
        std::to_string(m.drives()) + " drive channels");
  }
  if (response.channels() != m.responses()) {
    bad("--response " + a.response + ": " + std::to_string(response.channels()) + " channels, the model " + model_path +
        " has " + std::to_string(m.responses()) + " response channels");
  }
  if (rate_differs(drive.sample_rate(), m.sample_rate())) {
    bad("--drive " + a.drive + ": sampled at " + num(drive.sample_rate()) + " Hz, the model " + model_path +
        " at " + num(m.sample_rate()) + " Hz (nothing is resampled silently)");
  }
  if (rate_differs(response.sample_rate(), m.sample_rate())) {
    bad("--response " + a.response + ": sampled at " + num(response.sample_rate()) + " Hz, the model " +
        model_path + " at " + num(m.sample_rate()) + " Hz (nothing is resampled silently)");
  }
  if (drive.samples() != response.samples()) {
    bad("--drive " + a.drive + " has " + std::to_string(drive.samples()) + " samples, --response " + a.response + " " +
        std::to_string(response.samples()) + ": they must be one record");
  }
}

Eigen::VectorXd rms_rows(const Eigen::MatrixXd& x, Eigen::Index first, Eigen::Index count) {
  if (count <= 0) return {};
  return (x.middleRows(first, count).colwise().squaredNorm() / static_cast<double>(count)).cwiseSqrt().transpose();
}

void print_fit_table(const TimeHistory& drive, const rigdrive::control::PsiFit& f) {
  const bool held = f.holdout_samples > 0;
  const Eigen::VectorXd drive_rms = rms_rows(drive.data(), 0, drive.samples());
  std::printf("\ndrive residual RMS (drive - model's drive for the response), drive units:\n");
  std::printf("%-16s %-8s %12s | %12s %12s %7s", "drive channel", "unit", "RMS drive", "linear", "composite", "ratio");
  if (held) std::printf(" | %12s %12s %7s", "linear", "composite", "ratio");
  std::printf("\n%-16s %-8s %12s | %-34s", "", "", "", "training part");
  if (held) std::printf(" | %-34s", "held-out end");
  std::printf("\n");
  for (Eigen::Index c = 0; c < drive.channels(); ++c) {
    std::printf("%-16s %-8s %12.6g | %12.6g %12.6g %7.4f", drive.info(c).name.c_str(), drive.info(c).unit.c_str(),
                drive_rms[c], f.linear_train_rms[c], f.composite_train_rms[c], f.composite_train_rms[c] / f.linear_train_rms[c]);
    if (held) {
      std::printf(" | %12.6g %12.6g %7.4f", f.linear_holdout_rms[c], f.composite_holdout_rms[c],
                  f.composite_holdout_rms[c] / f.linear_holdout_rms[c]);
    }
    std::printf("\n");
  }
  std::printf("(ratio = composite / linear: below 1, psi explains part of what the linear part leaves)\n");
}

int run_train(const TrainArgs& a) {
  rigdrive::cli::check_output(a.out, {a.drive, a.response});  // -o may be --model itself: psi added to it
  using namespace rigdrive;
  control::NonlinearOptions o = training_options(a);
  const control::CompositeModelFile in = control::read_composite_file(a.model);
  const sysid::InverseFir& linear = in.linear.model;
  const TimeHistory drive = read_history("--drive", a.drive);
  const TimeHistory response = read_history("--response", a.response);
  check_against_model(linear, a, drive, response);
  const Eigen::Index L = drive.samples();
  const Eigen::Index train = L - static_cast<Eigen::Index>(std::floor(a.holdout * static_cast<double>(L)));
  if (train < 10) bad("the record has " + std::to_string(L) + " samples: too few to train on (" + std::to_string(train) + " before the held-out end)");

  std::printf("model %s: inverse FIR, %ld drives x %ld responses, lags %d..%d, %g Hz%s\n", a.model.c_str(),
              static_cast<long>(linear.drives()), static_cast<long>(linear.responses()), linear.kmin(), linear.kmax(),
              linear.sample_rate(), in.psi ? "; its psi is replaced" : "");
  std::printf("record %ld samples (%.1f s): training part 0..%ld, ", static_cast<long>(L),
              static_cast<double>(L) / linear.sample_rate(), static_cast<long>(train - 1));
  if (L > train) {
    std::printf("held out %ld..%ld\n", static_cast<long>(train), static_cast<long>(L - 1));
  } else {
    std::printf("nothing held out\n");
  }
  const Eigen::Index inputs = o.window.inputs(linear.responses());
  std::printf("psi: window %s (%ld inputs), up to %lld points, kernel %s, p = %s, C = %g, eps = %g (of the residual RMS)\n",
              o.window.describe().c_str(), static_cast<long>(inputs), a.points, a.kernel.c_str(), a.p.c_str(), a.C, a.eps);
  std::fflush(stdout);
  if (!a.quiet) {
    // A line every few seconds, whatever the speed of the machine: long trainings show they move.
    const auto started = std::chrono::steady_clock::now();
    auto last = std::make_shared<double>(0.0);
    o.svr.smo.progress_every = 1000;
    o.svr.smo.progress = [started, last](const svr::SmoProgress& p) {
      const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
      if (s - *last < 3.0) return true;
      *last = s;
      std::fprintf(stderr, "  %6.1f s  iteration %lld  gap %.3g  active %ld  support vectors %ld\n", s,
                   static_cast<long long>(p.iterations), p.gap, static_cast<long>(p.active), static_cast<long>(p.support_vectors));
      return true;
    };
  }

  // D_0 from the training part. Cut from the record, its residual near the cut would be wrong:
  // Hinv * r there needs up to -kmin samples of response beyond it, which the cut removes, and
  // mid-record at full amplitude that error is as large as the drive. So the targets are the
  // residual of the whole record, n - Hinv * r, handed over as the drive Hinv_seg * r_seg + that
  // residual (TrainingSet subtracts Hinv_seg * r_seg again; the rounding is 1e-16 relative).
  const Eigen::MatrixXd linear_residual = drive.data() - linear.apply(response.data());
  const TimeHistory response_part = response.segment(0, train);
  TimeHistory drive_part = drive.segment(0, train);
  drive_part.data() = linear.apply(response_part.data()) + linear_residual.topRows(train);
  control::TrainingSet set(o);
  set.add_record(linear, drive_part, response_part, true);
  const control::NonlinearPart psi = set.train();
  const svr::TrainReport& rep = set.last_report();
  std::printf("training points %ld x %ld inputs\n", static_cast<long>(set.size()), static_cast<long>(inputs));
  std::printf("dual objective %.10g\n", rep.dual_objective);
  std::printf("iterations %lld\n", static_cast<long long>(rep.iterations));
  std::printf("support vectors %ld (%ld at C)\n", static_cast<long>(rep.support_vectors), static_cast<long>(rep.bounded_support_vectors));
  std::printf("gap %.3g (tolerance %.3g) %s\n", rep.gap, a.tol, rep.converged ? "converged" : "NOT CONVERGED");
  std::printf("time %.3f s\n", rep.seconds);

  // The fit on the whole record: psi saw only `points` samples of the training part.
  const Eigen::MatrixXd composite_residual = linear_residual - psi.predict(response.data());
  control::PsiFit fit;
  fit.record = a.drive + " + " + a.response;
  fit.train_samples = train;
  fit.holdout_samples = L - train;
  fit.points = set.size();
  fit.dual_objective = rep.dual_objective;
  fit.gap = rep.gap;
  fit.seconds = rep.seconds;
  fit.iterations = rep.iterations;
  fit.converged = rep.converged;
  fit.linear_train_rms = rms_rows(linear_residual, 0, train);
  fit.composite_train_rms = rms_rows(composite_residual, 0, train);
  fit.linear_holdout_rms = rms_rows(linear_residual, train, L - train);
  fit.composite_holdout_rms = rms_rows(composite_residual, train, L - train);
  print_fit_table(drive, fit);

  const sysid::FitReport linear_fit = control::linear_fit_of(in.linear);
  control::write_composite_file(a.out, linear, &linear_fit, &psi, &fit);
  std::printf("wrote %s (composite model: Hinv + psi)\n", a.out.c_str());
  if (!rep.converged) {
    std::fprintf(stderr, "rigdrive train: warning: the solver stopped at gap %.3g above --tol %.3g; the model is written, "
                         "its fit is the table above\n", rep.gap, a.tol);
    return 3;
  }
  return 0;
}

rigdrive::cli::Runner setup_train(CLI::App& app) {
  auto args = std::make_shared<TrainArgs>();
  app.footer(
      "Fits psi on D_0 = { (phi_r(k), n(k) - (Hinv r)(k)) }, k sampled evenly from the training part of the record, "
      "targets scaled by their RMS per drive channel. Exit status 3: the solver stopped above --tol (the model is "
      "still written).");
  app.add_option("--model", args->model, "inverse model from `rigdrive sysid`, or a composite model (psi replaced)")->required();
  app.add_option("--drive", args->drive, "drive played (RPC III .drv, or .csv), e.g. the noise drive")->required();
  app.add_option("--response", args->response, "response recorded for it (RPC III .rsp, or .csv)")->required();
  app.add_option("-o,--output", args->out, "composite model file to write (MAT v5; may be --model itself)")->required();
  app.add_option("--window", args->window, "psi's regressor window FIRST:LAST:STRIDE in samples, e.g. -6:6:2")
      ->capture_default_str();
  app.add_option("--points", args->points, "training points sampled from the record (time grows ~ quadratically)")
      ->capture_default_str();
  app.add_option("--holdout", args->holdout, "fraction of the record, at its end, held out for the fit table")
      ->capture_default_str();
  app.add_option("--C", args->C, "box constraint C > 0")->capture_default_str();
  app.add_option("--eps", args->eps, "insensitive zone eps >= 0, in units of the residual's RMS")->capture_default_str();
  app.add_option("--p", args->p, "loss norm: 1, 2 or inf")->capture_default_str();
  app.add_option("--kernel", args->kernel, "rbf, polynomial or linear")->capture_default_str();
  app.add_option("--gamma", args->gamma, "kernel gamma; 0 = 1/inputs")->capture_default_str();
  app.add_option("--coef0", args->coef0, "polynomial coef0")->capture_default_str();
  app.add_option("--degree", args->degree, "polynomial degree")->capture_default_str();
  app.add_option("--tol", args->tol, "stopping tolerance on the optimality gap")->capture_default_str();
  app.add_option("--cache", args->cache_mb, "kernel cache size in MB")->capture_default_str();
  app.add_option("--solver", args->solver, "smo, or ipopt (reference; small sets only)")->capture_default_str();
  app.add_flag("--no-shrinking", args->no_shrinking, "turn shrinking off");
  app.add_flag("-q,--quiet", args->quiet, "no progress lines");
  return [args] { return run_train(*args); };
}

}  // namespace

RIGDRIVE_SUBCOMMAND("train", "Fit the composite model's nonlinear part psi on the residuals of its linear part", setup_train);
