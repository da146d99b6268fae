#include "drive_problem.hpp"

#include "rigdrive/signal/metrics.hpp"
#include "rigdrive/signal/sample_rate.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace rigdrive::limits::detail {

namespace {

[[noreturn]] void bad(const std::string& what) { throw std::invalid_argument("limits: " + what); }

std::string channel_label(const signal::TimeHistory& th, Eigen::Index c) {
  const std::string& name = th.info(c).name;
  return name.empty() ? "channel " + std::to_string(c + 1) : "channel '" + name + "'";
}

}  // namespace

std::vector<double> difference_coefficients(int order) {
  switch (order) {
    case 0: return {1.0};
    case 1: return {-1.0, 1.0};
    case 2: return {1.0, -2.0, 1.0};
    default: bad("difference_order must be 0, 1 or 2, got " + std::to_string(order));
  }
}

DriveProblem make_problem(const ForwardModel& model, const signal::TimeHistory& target, const DriveSolveOptions& o) {
  if (model.taps() == 0) bad("the forward model is empty");
  if (target.channels() != model.responses()) {
    bad("the target has " + std::to_string(target.channels()) + " channels, the forward model " +
        std::to_string(model.responses()) + " responses");
  }
  if (target.samples() < 2) bad("the target has " + std::to_string(target.samples()) + " samples, at least 2 needed");
  if (!signal::same_rate(target, model.sample_rate())) {
    bad("the target runs at " + signal::describe_rates(target, model.sample_rate(), "the model's rate"));
  }
  for (Eigen::Index c = 0; c < target.channels(); ++c) {
    for (Eigen::Index k = 0; k < target.samples(); ++k) {
      if (!std::isfinite(target(k, c))) {
        bad("target " + channel_label(target, c) + " has " + (std::isnan(target(k, c)) ? "NaN" : "Inf") +
            " at sample " + std::to_string(k) + " (t = " + std::to_string(static_cast<double>(k) * target.delta_t()) +
            " s)");
      }
    }
  }
  if (!(o.lambda >= 0.0) || !std::isfinite(o.lambda)) bad("lambda must be finite and >= 0, got " + std::to_string(o.lambda));
  (void)difference_coefficients(o.difference_order);
  if (!(o.window_s >= 0.0) || !(o.overlap_s >= 0.0)) bad("window and overlap must be >= 0 s");
  if (o.window_s > 0.0 && !(o.overlap_s < o.window_s)) {
    bad("the overlap (" + std::to_string(o.overlap_s) + " s) must be shorter than the window (" +
        std::to_string(o.window_s) + " s)");
  }

  DriveProblem p;
  p.n = model.drives();
  p.m = model.responses();
  p.samples = target.samples();
  p.max_lag = model.max_lag();
  p.order = o.difference_order;
  p.sample_rate = model.sample_rate();
  Eigen::VectorXd w = o.response_weights;
  if (w.size() == 0) {
    const Eigen::VectorXd r = signal::rms(target.data());
    w.resize(p.m);
    for (Eigen::Index j = 0; j < p.m; ++j) {
      if (!(r[j] > 0.0)) {
        bad("target " + channel_label(target, j) + " is zero throughout: give response weights, or leave the channel out");
      }
      w[j] = 1.0 / r[j];
    }
  } else {
    if (w.size() != p.m) bad(std::to_string(w.size()) + " response weights for " + std::to_string(p.m) + " responses");
    for (Eigen::Index j = 0; j < p.m; ++j) {
      if (!(w[j] > 0.0) || !std::isfinite(w[j])) bad("response weight " + std::to_string(j + 1) + " must be positive");
    }
  }
  double gain = 0.0;
  for (int i = 0; i <= p.max_lag; ++i) {
    p.hw.push_back(w.asDiagonal() * model.tap(i));
    gain += p.hw.back().squaredNorm();
  }
  gain /= static_cast<double>(p.n);
  if (!(gain > 0.0)) bad("the forward model is zero: no drive moves any response");
  p.penalty = o.lambda * gain;
  p.weights = w;
  p.aw = target.data() * w.asDiagonal();
  p.target_energy = p.aw.squaredNorm();

  const int K = p.max_lag;
  p.prefix.resize(static_cast<std::size_t>(K) + 1);
  for (int d = 0; d <= K; ++d) {
    auto& pd = p.prefix[static_cast<std::size_t>(d)];
    pd.reserve(static_cast<std::size_t>(K - d + 1));
    Eigen::MatrixXd sum = Eigen::MatrixXd::Zero(p.n, p.n);
    for (int j = d; j <= K; ++j) {
      sum.noalias() += p.hw[static_cast<std::size_t>(j)].transpose() * p.hw[static_cast<std::size_t>(j - d)];
      pd.push_back(sum);
    }
  }
  return p;
}

WindowSystem build_window(const DriveProblem& p, Eigen::Index first, Eigen::Index length, const Eigen::MatrixXd& drive) {
  const Eigen::Index n = p.n, m = p.m, W = length;
  const int K = p.max_lag;
  const std::vector<double> coef = difference_coefficients(p.order);
  const int order = p.order;
  WindowSystem s;
  s.first = first;
  s.length = length;
  s.n = n;
  auto fixed = [&](Eigen::Index global, Eigen::Index a) { return global >= 0 ? drive(global, a) : 0.0; };

  // The target minus the response the fixed drive before the window still produces in it.
  Eigen::MatrixXd a_eff = p.aw.middleRows(first, W);
  for (Eigen::Index k = 0; k < std::min<Eigen::Index>(K, W); ++k) {
    for (Eigen::Index i = k + 1; i <= K; ++i) {
      const Eigen::Index g = first + k - i;
      if (g < 0) break;
      a_eff.row(k) -= (p.hw[static_cast<std::size_t>(i)] * drive.row(g).transpose()).transpose();
    }
  }
  s.constant = a_eff.squaredNorm();

  // The penalty's band on one channel: dd[u * (order + 1) + e] = sum over difference rows of
  // coef products at (u, u + e), and its fixed part, rows crossing the window's start.
  std::vector<double> dd(static_cast<std::size_t>(W * (order + 1)), 0.0);
  s.rhs = Eigen::VectorXd::Zero(W * n);
  for (Eigen::Index k = 0; k < W; ++k) {
    for (int t1 = 0; t1 <= order; ++t1) {
      const Eigen::Index u = k - order + t1;
      if (u < 0) continue;
      for (int t2 = t1; t2 <= order; ++t2) {
        dd[static_cast<std::size_t>(u * (order + 1) + (t2 - t1))] += coef[static_cast<std::size_t>(t1)] * coef[static_cast<std::size_t>(t2)];
      }
    }
    if (k - order < 0) {
      for (Eigen::Index a = 0; a < n; ++a) {
        double r_fixed = 0.0;
        for (int t = 0; t <= order; ++t) {
          if (k - order + t < 0) r_fixed += coef[static_cast<std::size_t>(t)] * fixed(first + k - order + t, a);
        }
        if (r_fixed == 0.0) continue;
        s.constant += p.penalty * r_fixed * r_fixed;
        for (int t = 0; t <= order; ++t) {
          const Eigen::Index u = k - order + t;
          if (u >= 0) s.rhs[u * n + a] -= p.penalty * coef[static_cast<std::size_t>(t)] * r_fixed;
        }
      }
    }
  }

  // b(p) = sum_j hw(j)^T a_eff(p + j).
  for (Eigen::Index q = 0; q < W; ++q) {
    const Eigen::Index jmax = std::min<Eigen::Index>(K, W - 1 - q);
    for (Eigen::Index j = 0; j <= jmax; ++j) {
      s.rhs.segment(q * n, n).noalias() += p.hw[static_cast<std::size_t>(j)].transpose() * a_eff.row(q + j).transpose();
    }
  }
  (void)m;

  // Lower triangle, column (q, a): rows (q, b >= a), then (q + d, b) for d = 1..band.
  const Eigen::Index band = std::max<Eigen::Index>(K, order);
  const Eigen::Index unknowns = W * n;
  if (static_cast<double>(unknowns) * static_cast<double>((band + 1) * n) > 2.0e9) {
    throw std::invalid_argument("limits: a window of " + std::to_string(W) + " samples x " + std::to_string(n) +
                                " drives with " + std::to_string(K) + " lags is too large for one system; use a shorter window");
  }
  s.col_start.resize(static_cast<std::size_t>(unknowns) + 1);
  s.row.reserve(static_cast<std::size_t>(unknowns * (band + 1) * n));
  s.value.reserve(s.row.capacity());
  for (Eigen::Index q = 0; q < W; ++q) {
    const Eigen::Index dmax = std::min<Eigen::Index>(band, W - 1 - q);
    const Eigen::Index jmax = std::min<Eigen::Index>(K, W - 1 - q);
    for (Eigen::Index a = 0; a < n; ++a) {
      s.col_start[static_cast<std::size_t>(q * n + a)] = static_cast<int>(s.row.size());
      for (Eigen::Index d = 0; d <= dmax; ++d) {
        const Eigen::MatrixXd* block = d <= jmax ? &p.prefix[static_cast<std::size_t>(d)][static_cast<std::size_t>(jmax - d)] : nullptr;
        for (Eigen::Index b = d == 0 ? a : 0; b < n; ++b) {
          double v = block ? (*block)(a, b) : 0.0;
          if (b == a && d <= order) v += p.penalty * dd[static_cast<std::size_t>(q * (order + 1) + d)];
          s.row.push_back(static_cast<int>((q + d) * n + b));
          s.value.push_back(v);
        }
      }
    }
  }
  s.col_start.back() = static_cast<int>(s.row.size());
  return s;
}

double record_objective(const DriveProblem& p, const Eigen::MatrixXd& drive, const Eigen::MatrixXd& predicted) {
  double f = (predicted * p.weights.asDiagonal() - p.aw).squaredNorm();
  const std::vector<double> coef = difference_coefficients(p.order);
  for (Eigen::Index a = 0; a < drive.cols(); ++a) {
    for (Eigen::Index k = 0; k < drive.rows(); ++k) {
      double r = 0.0;
      for (int t = 0; t <= p.order; ++t) {
        const Eigen::Index g = k - p.order + t;
        if (g >= 0) r += coef[static_cast<std::size_t>(t)] * drive(g, a);
      }
      f += p.penalty * r * r;
    }
  }
  return f;
}

Eigen::VectorXd multiply(const WindowSystem& s, const Eigen::VectorXd& x) {
  Eigen::VectorXd y = Eigen::VectorXd::Zero(x.size());
  for (Eigen::Index j = 0; j < x.size(); ++j) {
    for (int e = s.col_start[static_cast<std::size_t>(j)]; e < s.col_start[static_cast<std::size_t>(j) + 1]; ++e) {
      const int i = s.row[static_cast<std::size_t>(e)];
      const double v = s.value[static_cast<std::size_t>(e)];
      y[i] += v * x[j];
      if (i != j) y[j] += v * x[i];
    }
  }
  return y;
}

double objective(const WindowSystem& s, const Eigen::VectorXd& x) {
  return x.dot(multiply(s, x)) - 2.0 * s.rhs.dot(x) + s.constant;
}

Eigen::VectorXd window_vector(const Eigen::MatrixXd& drive, Eigen::Index first, Eigen::Index length) {
  const Eigen::Index n = drive.cols();
  Eigen::VectorXd x(length * n);
  for (Eigen::Index k = 0; k < length; ++k) x.segment(k * n, n) = drive.row(first + k).transpose();
  return x;
}

void store_window(const Eigen::VectorXd& x, Eigen::Index first, Eigen::Index length, Eigen::MatrixXd& drive) {
  const Eigen::Index n = drive.cols();
  for (Eigen::Index k = 0; k < length; ++k) drive.row(first + k) = x.segment(k * n, n).transpose();
}

std::vector<Window> plan_windows(Eigen::Index samples, Eigen::Index window, Eigen::Index overlap) {
  std::vector<Window> out;
  if (window <= 0 || window >= samples) {
    out.push_back({0, samples, samples});
    return out;
  }
  const Eigen::Index step = std::max<Eigen::Index>(1, window - overlap);
  for (Eigen::Index first = 0;; first += step) {
    if (first + window >= samples) {
      out.push_back({first, samples - first, samples - first});
      break;
    }
    out.push_back({first, window, step});
  }
  return out;
}

}  // namespace rigdrive::limits::detail
