#include "rigdrive/svr/ipopt_solver.hpp"

#include <IpIpoptApplication.hpp>
#include <IpTNLP.hpp>

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

namespace rigdrive::svr {
namespace {

using Ipopt::Index;
using Ipopt::Number;

// Variables: G (l d, row-major), then t (l) for q = 2 / inf, or a (l d) for q = 1.
class DualNlp : public Ipopt::TNLP {
 public:
  DualNlp(const DualProblem& p, IpoptResult& out) : p_(p), out_(out), l_(static_cast<Index>(p.size())),
      d_(static_cast<Index>(p.outputs())) {
    const Eigen::Index l = p.size(), n = p.inputs.cols();
    K_.resize(l, l);
    std::vector<double> a(static_cast<std::size_t>(n)), b(a.size());
    for (Eigen::Index i = 0; i < l; ++i) {
      for (Eigen::Index k = 0; k < n; ++k) a[static_cast<std::size_t>(k)] = p.inputs(i, k);
      for (Eigen::Index j = 0; j <= i; ++j) {
        for (Eigen::Index k = 0; k < n; ++k) b[static_cast<std::size_t>(k)] = p.inputs(j, k);
        K_(i, j) = K_(j, i) = p.kernel(a.data(), b.data(), n);
      }
    }
  }

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac, Index& nnz_h, IndexStyleEnum& style) override {
    const Index ld = l_ * d_;
    style = C_STYLE;
    nnz_h = l_ * (l_ + 1) / 2 * d_;
    switch (p_.loss_norm) {
      case LossNorm::two:  // sum of G = 0 (d rows), ||G_i||^2 - t_i^2 <= -delta^2 (l rows)
        n = ld + l_;
        m = d_ + l_;
        nnz_jac = ld + (ld + l_);
        nnz_h += l_;
        break;
      case LossNorm::one:  // q = inf: G_ik - t_i <= 0, -G_ik - t_i <= 0
        n = ld + l_;
        m = d_ + 2 * ld;
        nnz_jac = ld + 4 * ld;
        break;
      case LossNorm::infinity:  // q = 1: G_ik - a_ik <= 0, -G_ik - a_ik <= 0, sum_k a_ik <= C
        n = 2 * ld;
        m = d_ + 2 * ld + l_;
        nnz_jac = ld + 4 * ld + ld;
        break;
    }
    return true;
  }

  bool get_bounds_info(Index n, Number* xl, Number* xu, Index m, Number* gl, Number* gu) override {
    const Index ld = l_ * d_;
    const double C = p_.C;
    for (Index v = 0; v < ld; ++v) {
      xl[v] = -C;
      xu[v] = C;
    }
    for (Index v = ld; v < n; ++v) {
      xl[v] = 0;
      xu[v] = p_.loss_norm == LossNorm::two ? std::sqrt(C * C + delta_ * delta_) : C;
    }
    for (Index c = 0; c < d_; ++c) gl[c] = gu[c] = 0;
    for (Index c = d_; c < m; ++c) {
      gl[c] = -2e19;  // Ipopt's -infinity
      gu[c] = 0;
    }
    if (p_.loss_norm == LossNorm::infinity)
      for (Index c = d_ + 2 * ld; c < m; ++c) gu[c] = C;
    if (p_.loss_norm == LossNorm::two)
      for (Index c = d_; c < m; ++c) gu[c] = -delta_ * delta_;
    return true;
  }

  bool get_starting_point(Index n, bool, Number* x, bool, Number*, Number*, Index, bool, Number*) override {
    for (Index v = 0; v < n; ++v) x[v] = v < l_ * d_ ? 0.0 : 0.5 * p_.C / static_cast<double>(d_);
    return true;
  }

  bool eval_f(Index n, const Number* x, bool, Number& f) override {
    const Index ld = l_ * d_;
    double quad = 0, lin = 0, pen = 0;
    for (Index i = 0; i < l_; ++i)
      for (Index k = 0; k < d_; ++k) {
        const double gik = x[i * d_ + k];
        double s = 0;
        for (Index j = 0; j < l_; ++j) s += K_(i, j) * x[j * d_ + k];
        quad += gik * s;
        lin += p_.targets(i, k) * gik;
      }
    for (Index v = ld; v < n; ++v) pen += x[v];
    f = 0.5 * quad - lin + p_.epsilon * pen;
    return true;
  }

  bool eval_grad_f(Index n, const Number* x, bool, Number* grad) override {
    const Index ld = l_ * d_;
    for (Index i = 0; i < l_; ++i)
      for (Index k = 0; k < d_; ++k) {
        double s = 0;
        for (Index j = 0; j < l_; ++j) s += K_(i, j) * x[j * d_ + k];
        grad[i * d_ + k] = s - p_.targets(i, k);
      }
    for (Index v = ld; v < n; ++v) grad[v] = p_.epsilon;
    return true;
  }

  bool eval_g(Index, const Number* x, bool, Index, Number* g) override {
    const Index ld = l_ * d_;
    for (Index k = 0; k < d_; ++k) {
      double s = 0;
      for (Index i = 0; i < l_; ++i) s += x[i * d_ + k];
      g[k] = s;
    }
    Index c = d_;
    switch (p_.loss_norm) {
      case LossNorm::two:
        for (Index i = 0; i < l_; ++i) {
          double s = 0;
          for (Index k = 0; k < d_; ++k) s += x[i * d_ + k] * x[i * d_ + k];
          g[c++] = s - x[ld + i] * x[ld + i];
        }
        break;
      case LossNorm::one:
        for (Index i = 0; i < l_; ++i)
          for (Index k = 0; k < d_; ++k) {
            g[c++] = x[i * d_ + k] - x[ld + i];
            g[c++] = -x[i * d_ + k] - x[ld + i];
          }
        break;
      case LossNorm::infinity:
        for (Index v = 0; v < ld; ++v) {
          g[c++] = x[v] - x[ld + v];
          g[c++] = -x[v] - x[ld + v];
        }
        for (Index i = 0; i < l_; ++i) {
          double s = 0;
          for (Index k = 0; k < d_; ++k) s += x[ld + i * d_ + k];
          g[c++] = s;
        }
        break;
    }
    return true;
  }

  bool eval_jac_g(Index, const Number* x, bool, Index, Index, Index* row, Index* col, Number* val) override {
    const Index ld = l_ * d_;
    Index e = 0;
    auto put = [&](Index r, Index c, double v) {
      if (val) {
        val[e] = v;
      } else {
        row[e] = r;
        col[e] = c;
      }
      ++e;
    };
    for (Index i = 0; i < l_; ++i)
      for (Index k = 0; k < d_; ++k) put(k, i * d_ + k, 1.0);
    Index c = d_;
    switch (p_.loss_norm) {
      case LossNorm::two:
        for (Index i = 0; i < l_; ++i, ++c) {
          for (Index k = 0; k < d_; ++k) put(c, i * d_ + k, val ? 2.0 * x[i * d_ + k] : 0.0);
          put(c, ld + i, val ? -2.0 * x[ld + i] : 0.0);
        }
        break;
      case LossNorm::one:
        for (Index i = 0; i < l_; ++i)
          for (Index k = 0; k < d_; ++k) {
            put(c, i * d_ + k, 1.0);
            put(c, ld + i, -1.0);
            ++c;
            put(c, i * d_ + k, -1.0);
            put(c, ld + i, -1.0);
            ++c;
          }
        break;
      case LossNorm::infinity:
        for (Index v = 0; v < ld; ++v) {
          put(c, v, 1.0);
          put(c, ld + v, -1.0);
          ++c;
          put(c, v, -1.0);
          put(c, ld + v, -1.0);
          ++c;
        }
        for (Index i = 0; i < l_; ++i, ++c)
          for (Index k = 0; k < d_; ++k) put(c, ld + i * d_ + k, 1.0);
        break;
    }
    return true;
  }

  bool eval_h(Index, const Number*, bool, Number obj_factor, Index, const Number* lambda, bool, Index, Index* row,
              Index* col, Number* val) override {
    const Index ld = l_ * d_;
    Index e = 0;
    for (Index i = 0; i < l_; ++i)
      for (Index j = 0; j <= i; ++j)
        for (Index k = 0; k < d_; ++k) {
          if (val) {
            val[e] = obj_factor * K_(i, j);
            if (i == j && p_.loss_norm == LossNorm::two) val[e] += 2.0 * lambda[d_ + i];
          } else {
            row[e] = i * d_ + k;
            col[e] = j * d_ + k;
          }
          ++e;
        }
    if (p_.loss_norm == LossNorm::two)
      for (Index i = 0; i < l_; ++i, ++e) {
        if (val) {
          val[e] = -2.0 * lambda[d_ + i];
        } else {
          row[e] = col[e] = ld + i;
        }
      }
    return true;
  }

  void finalize_solution(Ipopt::SolverReturn status, Index, const Number* x, const Number*, const Number*, Index,
                         const Number*, const Number* lambda, Number obj, const Ipopt::IpoptData*,
                         Ipopt::IpoptCalculatedQuantities*) override {
    out_.gamma.resize(l_, d_);
    for (Index i = 0; i < l_; ++i)
      for (Index k = 0; k < d_; ++k) out_.gamma(i, k) = x[i * d_ + k];
    out_.bias.resize(d_);
    // Ipopt's Lagrangian is f + lambda' g, so lambda of sum_i G_i = 0 is b (see dual.hpp).
    for (Index k = 0; k < d_; ++k) out_.bias(k) = lambda[k];
    out_.dual_objective = obj;
    out_.converged = status == Ipopt::SUCCESS;
  }

 private:
  // q = 2: t_i >= sqrt(||G_i||^2 + delta^2) rather than t_i >= ||G_i||. The exact cone has a
  // vanishing constraint gradient at its tip G_i = t_i = 0, where most rows end, and there Ipopt
  // stalled or declared the problem infeasible. The shift keeps t_i >= delta away from the tip;
  // the optimum then moves by at most eps l delta in value (~1e-8 relative on the test sets), and
  // the objective reported is the exact one of the Gamma found.
  const DualProblem& p_;
  IpoptResult& out_;
  Index l_, d_;
  Eigen::MatrixXd K_;
  double delta_ = 1e-6 * (p_.C + 1.0);
};

}  // namespace

IpoptResult solve_ipopt(const DualProblem& problem, double tolerance, Eigen::Index max_size) {
  problem.validate();
  if (problem.size() > max_size)
    throw std::invalid_argument("svr ipopt: " + std::to_string(problem.size()) +
                                " samples is too many for the dense reference solver (limit " +
                                std::to_string(max_size) + "); use the SMO solver");
  IpoptResult result;
  Ipopt::SmartPtr<Ipopt::TNLP> nlp = new DualNlp(problem, result);
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  app->Options()->SetNumericValue("tol", tolerance);
  app->Options()->SetIntegerValue("print_level", 0);
  app->Options()->SetStringValue("sb", "yes");
  app->Options()->SetIntegerValue("max_iter", 3000);
  // Ipopt relaxes bounds and inequalities by 1e-8 by default; the reference must be feasible.
  app->Options()->SetNumericValue("bound_relax_factor", 0.0);
  if (app->Initialize() != Ipopt::Solve_Succeeded) throw std::runtime_error("svr ipopt: initialization failed");
  const Ipopt::ApplicationReturnStatus status = app->OptimizeTNLP(nlp);
  result.status = static_cast<int>(status);
  // The objective of the Gamma returned (not Ipopt's, which counts t_i rather than ||Gamma_i||_q).
  if (result.gamma.size() > 0) result.dual_objective = dual_objective(problem, result.gamma);
  return result;
}

}  // namespace rigdrive::svr
