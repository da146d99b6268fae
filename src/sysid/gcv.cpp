#include "rigdrive/sysid/gcv.hpp"

#include <Eigen/Eigenvalues>

#include <cmath>
#include <limits>
#include <stdexcept>

namespace rigdrive::sysid {

namespace {

// RSS and df of every gamma from the eigen decomposition: with V^T (G + sQ) V = I and
// V^T G V = diag(mu), G + gamma Q = V^-T diag(mu + gamma nu) V^-1, nu = (1 - mu) / s.
struct Spectrum {
  Eigen::VectorXd mu, nu, c2;  // c2_i = sum over drives of (V^T Phi^T N)_i^2
  double drive_energy = 0.0;
  double l = 0.0, n = 0.0;

  double score(double gamma, double* df_out = nullptr) const {
    double rss = drive_energy, df = 0.0;
    for (Eigen::Index i = 0; i < mu.size(); ++i) {
      const double d = mu[i] + gamma * nu[i];
      if (!(d > 0.0)) continue;  // a direction neither data nor penalty sees: no contribution
      rss -= c2[i] * (mu[i] + 2.0 * gamma * nu[i]) / (d * d);
      df += mu[i] / d;
    }
    if (df_out) *df_out = df;
    rss = std::max(rss, 0.0);
    const double denom = 1.0 - df / l;
    if (!(denom > 0.0)) return std::numeric_limits<double>::infinity();
    return rss / (n * l) / (denom * denom);
  }
};

}  // namespace

GcvChoice choose_gamma_gcv(const NormalEquations& ne, const Eigen::MatrixXd& q, Eigen::Index samples) {
  const Eigen::Index mr = ne.gram.rows();
  if (q.rows() != mr || q.cols() != mr) throw std::invalid_argument("gcv: penalty size differs from the Gram matrix");
  const double tq = q.trace();
  if (!(tq > 0.0)) throw std::invalid_argument("gcv: the penalty is zero: choose a regularizer first");
  const double s = ne.gram.trace() / tq;
  const Eigen::MatrixXd pencil = ne.gram + s * q;
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> eig(ne.gram, pencil, Eigen::ComputeEigenvectors | Eigen::Ax_lBx);
  if (eig.info() != Eigen::Success) {
    throw std::runtime_error("gcv: G + s Q is not positive definite; the penalty does not cover the data's null space");
  }
  Spectrum sp;
  sp.mu = eig.eigenvalues().cwiseMax(0.0).cwiseMin(1.0);
  sp.nu = (1.0 - sp.mu.array()) / s;
  sp.c2 = (eig.eigenvectors().transpose() * ne.cross).rowwise().squaredNorm();
  sp.drive_energy = ne.drive_energy;
  sp.l = static_cast<double>(samples);
  sp.n = static_cast<double>(ne.cross.cols());

  GcvChoice out;
  const int points = 121;
  out.grid_gamma.resize(points);
  out.grid_score.resize(points);
  Eigen::Index best = 0;
  for (int i = 0; i < points; ++i) {
    const double lg = std::log10(s) - 10.0 + 12.0 * i / (points - 1);
    out.grid_gamma[i] = std::pow(10.0, lg);
    out.grid_score[i] = sp.score(out.grid_gamma[i]);
    if (out.grid_score[i] < out.grid_score[best]) best = i;
  }
  // Golden section on log10(gamma) between the best point's neighbours.
  double lo = std::log10(out.grid_gamma[std::max<Eigen::Index>(best - 1, 0)]);
  double hi = std::log10(out.grid_gamma[std::min<Eigen::Index>(best + 1, points - 1)]);
  const double g = (std::sqrt(5.0) - 1.0) / 2.0;
  double x1 = hi - g * (hi - lo), x2 = lo + g * (hi - lo);
  double f1 = sp.score(std::pow(10.0, x1)), f2 = sp.score(std::pow(10.0, x2));
  for (int it = 0; it < 40; ++it) {
    if (f1 < f2) {
      hi = x2; x2 = x1; f2 = f1; x1 = hi - g * (hi - lo); f1 = sp.score(std::pow(10.0, x1));
    } else {
      lo = x1; x1 = x2; f1 = f2; x2 = lo + g * (hi - lo); f2 = sp.score(std::pow(10.0, x2));
    }
  }
  out.gamma = std::pow(10.0, 0.5 * (lo + hi));
  out.score = sp.score(out.gamma, &out.effective_parameters);
  if (out.grid_score[best] < out.score) {
    out.gamma = out.grid_gamma[best];
    out.score = sp.score(out.gamma, &out.effective_parameters);
  }
  return out;
}

}  // namespace rigdrive::sysid
