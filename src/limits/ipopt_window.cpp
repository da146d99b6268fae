#include "ipopt_window.hpp"

#include <IpIpoptApplication.hpp>
#include <IpSolveStatistics.hpp>
#include <IpTNLP.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace rigdrive::limits::detail {

namespace {

using Ipopt::Index;
using Ipopt::Number;

class WindowNlp : public Ipopt::TNLP {
 public:
  WindowNlp(const WindowSystem& s, const std::vector<SampleLimits>& limits, const std::vector<LinearRow>& rows,
            const Eigen::VectorXd& start, double scale, IpoptWindowResult& out)
      : s_(s), limits_(limits), rows_(rows), start_(start), scale_(scale), out_(out) {}

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac, Index& nnz_h, IndexStyleEnum& style) override {
    n = static_cast<Index>(s_.unknowns());
    m = static_cast<Index>(rows_.size());
    nnz_jac = 0;
    for (const LinearRow& r : rows_) nnz_jac += r.count;
    nnz_h = static_cast<Index>(s_.value.size());
    style = C_STYLE;
    return true;
  }

  bool get_bounds_info(Index n, Number* xl, Number* xu, Index m, Number* gl, Number* gu) override {
    const auto channels = static_cast<Index>(s_.n);
    for (Index v = 0; v < n; ++v) {
      const SampleLimits& l = limits_[static_cast<std::size_t>(v % channels)];
      xl[v] = l.lower;
      xu[v] = l.upper;
    }
    for (Index r = 0; r < m; ++r) {
      gl[r] = rows_[static_cast<std::size_t>(r)].lower;
      gu[r] = rows_[static_cast<std::size_t>(r)].upper;
    }
    return true;
  }

  bool get_starting_point(Index n, bool init_x, Number* x, bool, Number*, Number*, Index, bool, Number*) override {
    if (!init_x) return false;
    for (Index v = 0; v < n; ++v) x[v] = start_[v];
    return true;
  }

  bool eval_f(Index n, const Number* x, bool, Number& f) override {
    const Eigen::Map<const Eigen::VectorXd> xv(x, n);
    f = objective(s_, xv) / scale_;
    return true;
  }

  bool eval_grad_f(Index n, const Number* x, bool, Number* grad) override {
    const Eigen::Map<const Eigen::VectorXd> xv(x, n);
    Eigen::Map<Eigen::VectorXd> g(grad, n);
    g = (2.0 / scale_) * (multiply(s_, xv) - s_.rhs);
    return true;
  }

  bool eval_g(Index, const Number* x, bool, Index m, Number* g) override {
    for (Index r = 0; r < m; ++r) {
      const LinearRow& row = rows_[static_cast<std::size_t>(r)];
      double v = 0.0;
      for (int t = 0; t < row.count; ++t) v += row.coef[t] * x[row.var[t]];
      g[r] = v;
    }
    return true;
  }

  bool eval_jac_g(Index, const Number*, bool, Index m, Index, Index* irow, Index* jcol, Number* val) override {
    Index e = 0;
    for (Index r = 0; r < m; ++r) {
      const LinearRow& row = rows_[static_cast<std::size_t>(r)];
      for (int t = 0; t < row.count; ++t, ++e) {
        if (val) {
          val[e] = row.coef[t];
        } else {
          irow[e] = r;
          jcol[e] = row.var[t];
        }
      }
    }
    return true;
  }

  // The Lagrangian's Hessian is obj_factor times the objective's (2 P / scale): the rows are linear.
  bool eval_h(Index, const Number*, bool, Number obj_factor, Index, const Number*, bool, Index nele, Index* irow,
              Index* jcol, Number* val) override {
    if (val) {
      const double f = obj_factor * 2.0 / scale_;
      for (Index e = 0; e < nele; ++e) val[e] = f * s_.value[static_cast<std::size_t>(e)];
      return true;
    }
    for (Index j = 0; j < static_cast<Index>(s_.unknowns()); ++j) {
      for (int e = s_.col_start[static_cast<std::size_t>(j)]; e < s_.col_start[static_cast<std::size_t>(j) + 1]; ++e) {
        irow[e] = s_.row[static_cast<std::size_t>(e)];  // row >= column: Ipopt's lower triangle
        jcol[e] = j;
      }
    }
    return true;
  }

  void finalize_solution(Ipopt::SolverReturn, Index n, const Number* x, const Number* z_L, const Number* z_U, Index m,
                         const Number*, const Number* lambda, Number, const Ipopt::IpoptData*,
                         Ipopt::IpoptCalculatedQuantities*) override {
    out_.x = Eigen::Map<const Eigen::VectorXd>(x, n);
    out_.lower_bound_multipliers = Eigen::Map<const Eigen::VectorXd>(z_L, n);
    out_.upper_bound_multipliers = Eigen::Map<const Eigen::VectorXd>(z_U, n);
    out_.row_multipliers = Eigen::Map<const Eigen::VectorXd>(lambda, m);
  }

 private:
  const WindowSystem& s_;
  const std::vector<SampleLimits>& limits_;
  const std::vector<LinearRow>& rows_;
  const Eigen::VectorXd& start_;
  double scale_;
  IpoptWindowResult& out_;
};

const char* status_text(Ipopt::ApplicationReturnStatus s) {
  switch (s) {
    case Ipopt::Solve_Succeeded: return "solved";
    case Ipopt::Solved_To_Acceptable_Level: return "solved to the acceptable level";
    case Ipopt::Infeasible_Problem_Detected: return "the limits are infeasible";
    case Ipopt::Search_Direction_Becomes_Too_Small: return "search direction too small";
    case Ipopt::Diverging_Iterates: return "iterates diverging";
    case Ipopt::Maximum_Iterations_Exceeded: return "maximum iterations exceeded";
    case Ipopt::Maximum_CpuTime_Exceeded: return "maximum CPU time exceeded";
    case Ipopt::Restoration_Failed: return "restoration phase failed (limits likely infeasible)";
    case Ipopt::Error_In_Step_Computation: return "error in step computation";
    case Ipopt::Invalid_Number_Detected: return "invalid number (NaN or Inf) detected";
    case Ipopt::Not_Enough_Degrees_Of_Freedom: return "not enough degrees of freedom";
    case Ipopt::Insufficient_Memory: return "insufficient memory";
    default: return "failed";
  }
}

}  // namespace

std::vector<SampleLimits> sample_limits(const std::vector<ActuatorLimits>& limits, double fs, double margin) {
  std::vector<SampleLimits> out;
  const double keep = 1.0 - margin;
  for (const ActuatorLimits& a : limits) {
    SampleLimits l;
    l.lower = a.hold_position_m - (a.hold_position_m - a.stroke_min_m) * keep;
    l.upper = a.hold_position_m + (a.stroke_max_m - a.hold_position_m) * keep;
    l.step = a.max_velocity_m_s / fs * keep;
    l.curvature = a.max_acceleration_m_s2 / (fs * fs) * keep;
    out.push_back(l);
  }
  return out;
}

std::vector<LinearRow> limit_rows(const std::vector<SampleLimits>& limits, Eigen::Index samples, Eigen::Index first,
                                  Eigen::Index length, const Eigen::MatrixXd& drive) {
  const auto n = static_cast<Eigen::Index>(limits.size());
  const Eigen::Index end = first + length;  // one past the window's last sample
  std::vector<LinearRow> rows;
  auto add = [&](LinearRow& row, Eigen::Index sample, Eigen::Index a, double coef, double& fixed) {
    if (sample >= first) {
      row.var[row.count] = static_cast<int>((sample - first) * n + a);
      row.coef[row.count] = coef;
      ++row.count;
    } else {
      fixed += coef * drive(sample, a);
    }
  };
  for (Eigen::Index a = 0; a < n; ++a) {
    const SampleLimits& l = limits[static_cast<std::size_t>(a)];
    for (Eigen::Index k = std::max<Eigen::Index>(1, first); k < end; ++k) {
      LinearRow row;
      row.limit = LinearRow::Limit::velocity;
      row.actuator = static_cast<int>(a);
      row.sample = k;
      double fixed = 0.0;
      add(row, k - 1, a, -1.0, fixed);
      add(row, k, a, 1.0, fixed);
      row.lower = -l.step - fixed;
      row.upper = l.step - fixed;
      rows.push_back(row);
    }
    for (Eigen::Index k = std::max<Eigen::Index>(1, first - 1); k <= std::min(end, samples) - 2; ++k) {
      LinearRow row;
      row.limit = LinearRow::Limit::acceleration;
      row.actuator = static_cast<int>(a);
      row.sample = k;
      double fixed = 0.0;
      add(row, k - 1, a, 1.0, fixed);
      add(row, k, a, -2.0, fixed);
      add(row, k + 1, a, 1.0, fixed);
      row.lower = -l.curvature - fixed;
      row.upper = l.curvature - fixed;
      rows.push_back(row);
    }
  }
  return rows;
}

IpoptWindowResult ipopt_solve_window(const WindowSystem& system, const std::vector<SampleLimits>& limits,
                                     const std::vector<LinearRow>& rows, const Eigen::VectorXd& start,
                                     const IpoptSettings& settings) {
  IpoptWindowResult out;
  Ipopt::SmartPtr<Ipopt::TNLP> nlp = new WindowNlp(system, limits, rows, start, settings.objective_scale, out);
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  auto& opt = *app->Options();
  opt.SetNumericValue("tol", settings.tolerance);
  opt.SetIntegerValue("max_iter", settings.max_iterations);
  opt.SetIntegerValue("print_level", 0);
  opt.SetStringValue("sb", "yes");
  // A convex QP: constant Hessian and Jacobians spare Ipopt every re-evaluation, and the
  // adaptive barrier update takes far fewer iterations on it than the monotone default.
  opt.SetStringValue("hessian_constant", "yes");
  opt.SetStringValue("jac_c_constant", "yes");
  opt.SetStringValue("jac_d_constant", "yes");
  opt.SetStringValue("mu_strategy", "adaptive");
  // The problem is scaled already (objective by ||W a||^2, drive in its own units): MUMPS's
  // MC64 permutation and scaling cost a third of the solve time here and bought nothing.
  opt.SetIntegerValue("mumps_permuting_scaling", 0);
  opt.SetIntegerValue("mumps_scaling", 0);
  // Ipopt relaxes bounds by 1e-8 by default: the stroke must hold exactly.
  opt.SetNumericValue("bound_relax_factor", 0.0);
  if (app->Initialize() != Ipopt::Solve_Succeeded) throw std::runtime_error("limits: Ipopt initialization failed");
  const Ipopt::ApplicationReturnStatus status = app->OptimizeTNLP(nlp);
  out.status = static_cast<int>(status);
  out.solved = status == Ipopt::Solve_Succeeded || status == Ipopt::Solved_To_Acceptable_Level;
  out.infeasible = status == Ipopt::Infeasible_Problem_Detected || status == Ipopt::Restoration_Failed;
  out.status_text = status_text(status);
  if (Ipopt::IsValid(app->Statistics())) out.iterations = app->Statistics()->IterationCount();
  return out;
}

}  // namespace rigdrive::limits::detail
