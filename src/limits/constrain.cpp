#include "rigdrive/limits/constrain.hpp"

#include "drive_problem.hpp"
#include "ipopt_window.hpp"

#include "rigdrive/signal/metrics.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

namespace rigdrive::limits {

namespace {

std::string window_text(const detail::Window& w, double fs) {
  char s[160];
  std::snprintf(s, sizeof s, "window of samples %ld..%ld (t = %.2f..%.2f s)", static_cast<long>(w.first),
                static_cast<long>(w.first + w.length - 1), static_cast<double>(w.first) / fs,
                static_cast<double>(w.first + w.length - 1) / fs);
  return s;
}

}  // namespace

ConstrainedDrive constrain_drive(const ForwardModel& model, const signal::TimeHistory& target,
                                 const std::vector<ActuatorLimits>& limits, const ConstrainOptions& o) {
  validate_limits(limits, model.drives());
  if (!(o.margin >= 0.0 && o.margin < 0.5)) {
    throw std::invalid_argument("limits: the margin must lie in [0, 0.5), got " + std::to_string(o.margin));
  }
  if (!(o.window_s >= 0.0) || !(o.overlap_s >= 0.0) || (o.window_s > 0.0 && !(o.overlap_s < o.window_s))) {
    throw std::invalid_argument("limits: the constrained solve's window (" + std::to_string(o.window_s) +
                                " s) must be >= 0 and longer than its overlap (" + std::to_string(o.overlap_s) + " s)");
  }
  if (!(o.tolerance > 0.0) || o.max_iterations < 1) {
    throw std::invalid_argument("limits: Ipopt's tolerance must be > 0 and max_iterations >= 1");
  }
  ConstrainedDrive out;
  out.unconstrained = solve_drive(model, target, o.solve);
  const double fs = model.sample_rate();
  if (o.skip_when_feasible && within_limits(out.unconstrained.drive, limits)) {
    out.drive = out.unconstrained.drive;
    out.predicted_response = out.unconstrained.predicted_response;
    out.predicted_error_ratio = out.unconstrained.predicted_error_ratio;
    out.objective = out.unconstrained.objective;
    out.use = limit_use(out.drive, limits);
    return out;
  }

  const auto t0 = std::chrono::steady_clock::now();
  const detail::DriveProblem p = detail::make_problem(model, target, o.solve);
  const std::vector<detail::SampleLimits> sl = detail::sample_limits(limits, fs, o.margin);
  const auto samples_of = [&](double s) { return static_cast<Eigen::Index>(std::llround(s * fs)); };
  const std::vector<detail::Window> windows =
      detail::plan_windows(p.samples, samples_of(o.window_s), samples_of(o.overlap_s));
  const Eigen::MatrixXd& start_drive = out.unconstrained.drive.data();
  Eigen::MatrixXd drive = Eigen::MatrixXd::Zero(p.samples, p.n);
  for (const detail::Window& w : windows) {
    const detail::WindowSystem system = detail::build_window(p, w.first, w.length, drive);
    const std::vector<detail::LinearRow> rows = detail::limit_rows(sl, p.samples, w.first, w.length, drive);
    Eigen::VectorXd start = detail::window_vector(start_drive, w.first, w.length);
    for (Eigen::Index v = 0; v < start.size(); ++v) {
      const detail::SampleLimits& l = sl[static_cast<std::size_t>(v % p.n)];
      start[v] = std::clamp(start[v], l.lower, l.upper);
    }
    detail::IpoptSettings settings;
    settings.tolerance = o.tolerance;
    settings.max_iterations = o.max_iterations;
    const double energy = p.target_energy * static_cast<double>(w.length) / static_cast<double>(p.samples);
    settings.objective_scale = energy > 0.0 ? energy : 1.0;
    const detail::IpoptWindowResult r = detail::ipopt_solve_window(system, sl, rows, start, settings);
    out.iterations += r.iterations;
    const std::string where = window_text(w, fs);
    if (r.infeasible) {
      throw LimitsError(LimitsError::Kind::infeasible,
                        "limits: infeasible limits in the " + where + ": Ipopt: " + r.status_text +
                            ". The drive committed before this window moves too fast to stay within stroke "
                            "and acceleration; lengthen the overlap or check the limits. The unconstrained drive is kept.",
                        out.unconstrained);
    }
    if (!r.solved) {
      throw LimitsError(LimitsError::Kind::not_converged,
                        "limits: Ipopt did not converge in the " + where + " after " + std::to_string(r.iterations) +
                            " iterations: " + r.status_text +
                            ". Raise max_iterations, loosen the tolerance or increase lambda. The unconstrained drive is kept.",
                        out.unconstrained);
    }
    if (r.x.size() != system.unknowns() || !r.x.allFinite()) {
      throw LimitsError(LimitsError::Kind::not_finite,
                        "limits: Ipopt returned non-finite drive samples in the " + where +
                            ". The unconstrained drive is kept.",
                        out.unconstrained);
    }
    detail::store_window(r.x, w.first, w.keep, drive);
  }
  out.optimizer_ran = true;
  out.windows = static_cast<int>(windows.size());
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  out.drive = signal::TimeHistory(out.unconstrained.drive.channel_infos(), fs, drive);
  out.use = limit_use(out.drive, limits);
  if (!within_limits(out.drive, limits)) {
    throw LimitsError(LimitsError::Kind::not_converged,
                      "limits: the constrained drive still exceeds a limit (margin " + std::to_string(o.margin) +
                          " too small for Ipopt's tolerance?):\n" + describe(out.use) +
                          "The unconstrained drive is kept.",
                      out.unconstrained);
  }
  out.predicted_response = signal::TimeHistory(out.unconstrained.predicted_response.channel_infos(), fs, model.apply(drive));
  out.predicted_error_ratio = signal::rms_error_ratio(target.data(), out.predicted_response.data());
  out.objective = detail::record_objective(p, drive, out.predicted_response.data());
  return out;
}

}  // namespace rigdrive::limits
