#include "rigdrive/svr/dual.hpp"

#include "simplex.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace rigdrive::svr {

void DualProblem::validate() const {
  if (inputs.rows() == 0) throw std::invalid_argument("svr: the training set is empty");
  if (inputs.cols() == 0) throw std::invalid_argument("svr: the inputs have no columns");
  if (targets.cols() == 0) throw std::invalid_argument("svr: the targets have no columns");
  if (targets.rows() != inputs.rows())
    throw std::invalid_argument("svr: " + std::to_string(inputs.rows()) + " input rows but " +
                                std::to_string(targets.rows()) + " target rows");
  if (!(C > 0) || !std::isfinite(C)) throw std::invalid_argument("svr: C must be > 0 and finite, got " + std::to_string(C));
  if (!(epsilon >= 0) || !std::isfinite(epsilon))
    throw std::invalid_argument("svr: epsilon must be >= 0 and finite, got " + std::to_string(epsilon));
  for (Eigen::Index r = 0; r < inputs.rows(); ++r) {
    if (!inputs.row(r).allFinite())
      throw std::invalid_argument("svr: sample " + std::to_string(r + 1) + " has a NaN or Inf input");
    if (!targets.row(r).allFinite())
      throw std::invalid_argument("svr: sample " + std::to_string(r + 1) + " has a NaN or Inf target");
  }
}

double dual_objective(const DualProblem& problem, const Eigen::Ref<const Eigen::MatrixXd>& gamma) {
  const Eigen::Index l = problem.size(), n = problem.inputs.cols(), d = problem.outputs();
  const Eigen::MatrixXd xr = problem.inputs;  // contiguous column-major copy; rows gathered below
  std::vector<double> xi(static_cast<std::size_t>(n)), xj(static_cast<std::size_t>(n));
  double quad = 0, lin = 0, pen = 0;
  for (Eigen::Index i = 0; i < l; ++i) {
    const Eigen::VectorXd gi = gamma.row(i).transpose();
    if (gi.squaredNorm() == 0) continue;
    for (Eigen::Index k = 0; k < n; ++k) xi[static_cast<std::size_t>(k)] = xr(i, k);
    for (Eigen::Index j = 0; j < l; ++j) {
      const double dotg = gamma.row(j).dot(gamma.row(i));
      if (dotg == 0) continue;
      for (Eigen::Index k = 0; k < n; ++k) xj[static_cast<std::size_t>(k)] = xr(j, k);
      quad += problem.kernel(xi.data(), xj.data(), n) * dotg;
    }
    lin += problem.targets.row(i).dot(gamma.row(i));
    pen += dual_norm(gi.data(), d, problem.loss_norm);
  }
  return 0.5 * quad - lin + problem.epsilon * pen;
}

namespace {

double sign(double x) { return x > 0 ? 1.0 : (x < 0 ? -1.0 : 0.0); }


// Squared distance of w from t * subdifferential of ||.||_q at G != 0.
double distance2_to_scaled_subdifferential(const Eigen::VectorXd& w, const Eigen::VectorXd& g, double t,
                                           LossNorm p) {
  const Eigen::Index d = w.size();
  switch (p) {
    case LossNorm::two: return (w - t * g / g.norm()).squaredNorm();
    case LossNorm::infinity: {  // q = 1
      double s = 0;
      for (Eigen::Index k = 0; k < d; ++k) {
        const double e = g(k) != 0 ? w(k) - t * sign(g(k)) : std::max(std::abs(w(k)) - t, 0.0);
        s += e * e;
      }
      return s;
    }
    case LossNorm::one: {  // q = inf: t times the face of the l1 ball on the maximal coordinates
      const double n = g.cwiseAbs().maxCoeff();
      double s = 0;
      std::vector<double> face;
      std::vector<Eigen::Index> idx;
      for (Eigen::Index k = 0; k < d; ++k) {
        if (std::abs(g(k)) >= n * (1 - 1e-9)) {
          idx.push_back(k);
          face.push_back(sign(g(k)) * w(k) / t);
        } else {
          s += w(k) * w(k);
        }
      }
      const auto z = detail::project_simplex(face);
      for (std::size_t m = 0; m < idx.size(); ++m) {
        const double e = sign(g(idx[m])) * w(idx[m]) - t * z[m];
        s += e * e;
      }
      return s;
    }
  }
  return 0;
}

}  // namespace

double optimality_residual(const DualProblem& problem, const Eigen::Ref<const Eigen::MatrixXd>& gamma,
                           const Eigen::Ref<const Eigen::VectorXd>& bias) {
  const Eigen::Index l = problem.size(), n = problem.inputs.cols(), d = problem.outputs();
  const double C = problem.C, eps = problem.epsilon;
  if (gamma.rows() != l || gamma.cols() != d || bias.size() != d)
    throw std::invalid_argument("optimality_residual: shapes do not match the problem");
  const Eigen::VectorXd sum = gamma.colwise().sum().transpose();
  if (sum.cwiseAbs().maxCoeff() > 1e-9 * C * static_cast<double>(l))
    return std::numeric_limits<double>::infinity();
  std::vector<double> xi(static_cast<std::size_t>(n)), xj(static_cast<std::size_t>(n));
  double worst = 0;
  for (Eigen::Index i = 0; i < l; ++i) {
    const Eigen::VectorXd gi = gamma.row(i).transpose();
    const double norm = dual_norm(gi.data(), d, problem.loss_norm);
    if (norm > C * (1 + 1e-9)) return std::numeric_limits<double>::infinity();
    for (Eigen::Index k = 0; k < n; ++k) xi[static_cast<std::size_t>(k)] = problem.inputs(i, k);
    Eigen::VectorXd grad = -problem.targets.row(i).transpose();
    for (Eigen::Index j = 0; j < l; ++j) {
      if (gamma.row(j).squaredNorm() == 0) continue;
      for (Eigen::Index k = 0; k < n; ++k) xj[static_cast<std::size_t>(k)] = problem.inputs(j, k);
      grad += problem.kernel(xi.data(), xj.data(), n) * gamma.row(j).transpose();
    }
    const Eigen::VectorXd w = -(grad + bias);  // the residual y_i - psi(x_i)
    double dist2 = 0;
    if (norm <= 1e-12 * C) {
      // G_i = 0: the residual must lie in the eps ball of the loss norm p; distance via Moreau:
      // dist(w, eps B_p) = || prox_{eps ||.||_q}(w) ||.
      Eigen::VectorXd u(d);
      prox_dual_norm_ball(w.data(), d, eps, std::numeric_limits<double>::infinity(), problem.loss_norm,
                          u.data());
      dist2 = u.squaredNorm();
    } else if (norm < C * (1 - 1e-9)) {
      dist2 = distance2_to_scaled_subdifferential(w, gi, eps, problem.loss_norm);
    } else {
      // On the ball: w in t * subdifferential for some t >= eps; golden-section search in t
      // (the distance to a convex cone slice is convex in t).
      double lo = eps, hi = eps + 2.0 * (w.lpNorm<1>() + 1.0);
      const double phi = 0.5 * (std::sqrt(5.0) - 1.0);
      double a = hi - phi * (hi - lo), b = lo + phi * (hi - lo);
      double fa = distance2_to_scaled_subdifferential(w, gi, a, problem.loss_norm);
      double fb = distance2_to_scaled_subdifferential(w, gi, b, problem.loss_norm);
      for (int it = 0; it < 200; ++it) {
        if (fa < fb) {
          hi = b; b = a; fb = fa; a = hi - phi * (hi - lo);
          fa = distance2_to_scaled_subdifferential(w, gi, a, problem.loss_norm);
        } else {
          lo = a; a = b; fa = fb; b = lo + phi * (hi - lo);
          fb = distance2_to_scaled_subdifferential(w, gi, b, problem.loss_norm);
        }
      }
      dist2 = std::min({fa, fb, distance2_to_scaled_subdifferential(w, gi, eps, problem.loss_norm)});
    }
    worst = std::max(worst, std::sqrt(dist2));
  }
  return worst;
}

}  // namespace rigdrive::svr
