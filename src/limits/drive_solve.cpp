#include "rigdrive/limits/drive_solve.hpp"

#include "cholmod_solve.hpp"
#include "drive_problem.hpp"

#include "rigdrive/signal/metrics.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

namespace rigdrive::limits {

namespace {

std::vector<signal::ChannelInfo> or_numbered(const std::vector<signal::ChannelInfo>& names, Eigen::Index count,
                                             const char* prefix) {
  if (static_cast<Eigen::Index>(names.size()) == count) return names;
  return signal::numbered_channels(count, "", prefix);
}

}  // namespace

DriveSolution solve_drive(const ForwardModel& model, const signal::TimeHistory& target, const DriveSolveOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  const detail::DriveProblem p = detail::make_problem(model, target, o);
  const auto samples_of = [&](double s) { return static_cast<Eigen::Index>(std::llround(s * p.sample_rate)); };
  const std::vector<detail::Window> windows =
      detail::plan_windows(p.samples, samples_of(o.window_s), samples_of(o.overlap_s));

  Eigen::MatrixXd drive = Eigen::MatrixXd::Zero(p.samples, p.n);
  DriveSolution out;
  out.reciprocal_condition = std::numeric_limits<double>::infinity();
  out.objective = 0.0;
  for (const detail::Window& w : windows) {
    const detail::WindowSystem system = detail::build_window(p, w.first, w.length, drive);
    const detail::CholmodResult r = detail::cholmod_solve(system);
    detail::store_window(r.x, w.first, w.keep, drive);
    out.reciprocal_condition = std::min(out.reciprocal_condition, r.reciprocal_condition);
  }
  out.windows = static_cast<int>(windows.size());
  out.drive = signal::TimeHistory(or_numbered(model.drive_channels(), p.n, "DRIVE"), target.sample_rate(), drive);
  out.predicted_response =
      signal::TimeHistory(or_numbered(model.response_channels(), p.m, "RESPONSE"), target.sample_rate(), model.apply(drive));
  out.predicted_error_ratio = signal::rms_error_ratio(target.data(), out.predicted_response.data());
  out.objective = detail::record_objective(p, drive, out.predicted_response.data());
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace rigdrive::limits
