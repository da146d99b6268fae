#include "sphere_newton.hpp"

#include <Eigen/LU>
#include <Eigen/QR>

#include <algorithm>
#include <cmath>
#include <vector>

namespace rigdrive::svr::detail {
namespace {

// An orthonormal basis of the tangent space at the unit vector n (d x (d - 1)): the columns after
// the first of the Householder Q that takes e_1 to n.
Eigen::MatrixXd tangent_basis(const Eigen::VectorXd& n) {
  const Eigen::Index d = n.size();
  const Eigen::MatrixXd column = n;
  const Eigen::HouseholderQR<Eigen::MatrixXd> qr(column);
  const Eigen::MatrixXd Q = qr.householderQ() * Eigen::MatrixXd::Identity(d, d);
  return Q.rightCols(d - 1);
}

struct Problem {
  const Eigen::MatrixXd& K;
  const Eigen::MatrixXd& Y;
  double C, eps;
  Eigen::Index bound;  // rows [0, bound) on their balls, the rest free
};

struct State {
  std::vector<Eigen::MatrixXd> T;  // bound rows' tangent bases
  Eigen::VectorXd rho;             // bound rows' n_i . r_i
  Eigen::VectorXd e;               // the equations' residuals, stacked as the unknowns
  double worst = 0;
  bool in_structure = true;
};

// Unknowns and equations are stacked alike: (d - 1) per bound row, d per free row, d for b.
Eigen::Index offset(const Problem& p, Eigen::Index i, Eigen::Index d) {
  return i < p.bound ? i * (d - 1) : p.bound * (d - 1) + (i - p.bound) * d;
}

State evaluate(const Problem& p, const Eigen::MatrixXd& G, const Eigen::VectorXd& b) {
  const Eigen::Index m = G.rows(), d = G.cols(), size = offset(p, m, d) + d;
  State s;
  Eigen::MatrixXd R = p.Y - p.K * G;
  R.rowwise() -= b.transpose();
  s.T.resize(static_cast<std::size_t>(p.bound));
  s.rho.resize(p.bound);
  s.e.resize(size);
  for (Eigen::Index i = 0; i < m; ++i) {
    const Eigen::VectorXd r = R.row(i).transpose();
    const double gn = G.row(i).norm();
    const Eigen::VectorXd n = G.row(i).transpose() / gn;
    if (i < p.bound) {
      s.T[static_cast<std::size_t>(i)] = tangent_basis(n);
      s.rho(i) = n.dot(r);
      s.e.segment(offset(p, i, d), d - 1) = s.T[static_cast<std::size_t>(i)].transpose() * r;
      if (s.rho(i) < p.eps) s.in_structure = false;
    } else {
      s.e.segment(offset(p, i, d), d) = r - p.eps * n;
      if (!(gn > 0 && gn < p.C)) s.in_structure = false;
    }
  }
  s.e.tail(d) = G.colwise().sum().transpose();
  s.worst = s.e.cwiseAbs().maxCoeff();
  return s;
}

}  // namespace

SphereNewtonResult solve_on_spheres(const Eigen::MatrixXd& K, const Eigen::MatrixXd& Y, double C, double epsilon,
                                    Eigen::Index bound, Eigen::MatrixXd& G, Eigen::VectorXd& b, double tol) {
  const Problem p{K, Y, C, epsilon, bound};
  const Eigen::Index m = G.rows(), d = G.cols(), q = d - 1, size = offset(p, m, d) + d;
  SphereNewtonResult out;
  if (m == 0 || d < 2) return out;
  State s = evaluate(p, G, b);
  // How unknown k of row j moves G_j: C T_j (bound) or the identity (free).
  auto basis = [&](Eigen::Index j) -> Eigen::MatrixXd {
    return j < bound ? Eigen::MatrixXd(C * s.T[static_cast<std::size_t>(j)]) : Eigen::MatrixXd::Identity(d, d);
  };
  Eigen::MatrixXd A(size, size);
  Eigen::VectorXd rhs(size);
  double last = INFINITY;
  for (int it = 0; it < 12; ++it) {
    out.iterations = it;
    out.residual = s.worst;
    if (!s.in_structure) return out;
    if (s.worst <= tol) {
      out.converged = true;
      return out;
    }
    // Near the optimum of its structure Newton's residual falls quadratically; one that does not
    // halve after the first steps is far from it (or the structure's optimum is not unique), and
    // each further factorization would be wasted.
    if (it >= 3 && s.worst > 0.5 * last) return out;
    last = s.worst;
    A.setZero();
    std::vector<Eigen::MatrixXd> B(static_cast<std::size_t>(m));
    for (Eigen::Index j = 0; j < m; ++j) B[static_cast<std::size_t>(j)] = basis(j);
    for (Eigen::Index i = 0; i < m; ++i) {
      const Eigen::MatrixXd& Bi = B[static_cast<std::size_t>(i)];
      const Eigen::Index oi = offset(p, i, d), wi = Bi.cols();
      for (Eigen::Index j = 0; j < m; ++j) {
        const Eigen::MatrixXd& Bj = B[static_cast<std::size_t>(j)];
        A.block(oi, offset(p, j, d), wi, Bj.cols()) = K(i, j) * (Bi.transpose() * Bj);
      }
      if (i < bound) {
        A.block(oi, oi, wi, wi).diagonal().array() += C * s.rho(i);
        rhs.segment(oi, wi) = C * s.e.segment(oi, wi);
      } else {
        const double gn = G.row(i).norm();
        const Eigen::VectorXd n = G.row(i).transpose() / gn;
        A.block(oi, oi, d, d) += (epsilon / gn) * (Eigen::MatrixXd::Identity(d, d) - n * n.transpose());
        rhs.segment(oi, d) = s.e.segment(oi, d);
      }
      A.block(oi, size - d, wi, d) = Bi.transpose();
      A.block(size - d, oi, d, wi) = Bi;
    }
    rhs.tail(d) = -s.e.tail(d);
    const Eigen::VectorXd step = A.partialPivLu().solve(rhs);
    if (!step.allFinite()) return out;
    // Backtracking on the largest residual: the full step where the linearisation holds.
    bool improved = false;
    for (double t = 1; t > 1e-4 && !improved; t *= 0.5) {
      Eigen::MatrixXd next = G;
      for (Eigen::Index i = 0; i < m; ++i) {
        const Eigen::Index oi = offset(p, i, d);
        if (i < bound) {
          const Eigen::VectorXd n = G.row(i).transpose() / G.row(i).norm();
          const Eigen::VectorXd moved = n + t * s.T[static_cast<std::size_t>(i)] * step.segment(oi, q);
          next.row(i) = C * moved.normalized().transpose();
        } else {
          next.row(i) += t * step.segment(oi, d).transpose();
        }
      }
      const Eigen::VectorXd next_b = b + t * step.tail(d);
      State ns = evaluate(p, next, next_b);
      if (ns.worst < s.worst) {
        G = next;
        b = next_b;
        s = std::move(ns);
        improved = true;
      }
    }
    if (!improved) return out;
  }
  out.residual = s.worst;
  out.converged = s.worst <= tol && s.in_structure;
  return out;
}

}  // namespace rigdrive::svr::detail
