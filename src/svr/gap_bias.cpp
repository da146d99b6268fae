#include "gap_bias.hpp"

#include <Eigen/Core>

#include <algorithm>
#include <cmath>

namespace rigdrive::svr::detail {

// The ellipsoid method with deep cuts (Bland, Goldfarb and Todd 1981). The ellipsoid
// E = { x : (x - c)^T P^-1 (x - c) <= 1 } holds every point of the starting ball at which h is at
// most the best value seen: at the centre c, convexity gives h(x) >= h(c) + s.(x - c), so the
// points with h(x) <= best lie in the half of E where s.(x - c) <= best - h(c), and E is replaced
// by the smallest ellipsoid holding that part. Its volume falls by at least exp(-1 / (2 (d + 1)))
// per cut. The same inequality bounds h from below over E by h(c) - sqrt(s^T P s).
GapBiasResult minimise_worst_distance(const WorstDistance& h, Eigen::Index d, double radius, double* b,
                                      double relative_accuracy, double good_enough, double hopeless,
                                      int max_evaluations) {
  Eigen::Map<Eigen::VectorXd> best(b, d);
  Eigen::VectorXd c = best, s(d);
  Eigen::MatrixXd P = Eigen::MatrixXd::Identity(d, d) * (radius * radius);
  const auto n = static_cast<double>(d);
  GapBiasResult r;
  double fc = h(c.data(), s.data());
  r.worst = fc;
  r.evaluations = 1;
  while (true) {
    const Eigen::VectorXd Ps = P * s;
    const double width = std::sqrt(std::max(s.dot(Ps), 0.0));  // max of s.(x - c) over E
    if (!(width > 0)) break;  // h(c) = 0, or E has collapsed below rounding
    r.lower_bound = std::max(r.lower_bound, fc - width);
    if (r.worst <= good_enough || r.lower_bound > hopeless || r.worst - r.lower_bound <= relative_accuracy * r.worst ||
        r.evaluations >= max_evaluations)
      break;
    // Deep cut at the level of the best value: alpha in [0, 1) (alpha >= 1 would mean the lower
    // bound has met the best value, caught above).
    const double alpha = (fc - r.worst) / width;
    const Eigen::VectorXd step = Ps / width;
    if (d == 1) {  // an interval: keep the part of [c - w, c + w] on the descent side of the cut
      c -= 0.5 * (1 + alpha) * step;
      P *= 0.25 * (1 - alpha) * (1 - alpha);
    } else {
      c -= (1 + n * alpha) / (n + 1) * step;
      P = (n * n / (n * n - 1) * (1 - alpha * alpha)) *
          (P - (2 * (1 + n * alpha) / ((n + 1) * (1 + alpha))) * (step * step.transpose()));
      P = 0.5 * (P + P.transpose()).eval();  // rounding would otherwise make it drift from symmetric
    }
    fc = h(c.data(), s.data());
    ++r.evaluations;
    if (fc < r.worst) {
      r.worst = fc;
      best = c;
    }
  }
  return r;
}

}  // namespace rigdrive::svr::detail
