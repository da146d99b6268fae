#pragma once
// The final phase for p = 2 (d > 1), steered by the bias from the first step: the coordinate
// axes see a row on its ball as a half-line on every axis where its optimality set is a ray, and
// an axis phase first left twice its own work to the final phase. Every optimality set has a
// closed form (bias_set.hpp): a ball of radius eps around -g_i (G_i = 0), the point
// w_i = -g_i - eps n_i (free), the ray w_i - s n_i, s >= 0 (on the ball, n_i = G_i / ||G_i||).
// b is the mean of the free rows' points, from which the worst row always has a partner violating
// by at least its distance, so the gap does reach the tolerance. The partner is the row whose set
// is farthest from S_i for its curvature, dist(S_i, S_j)^2 / eta (LIBSVM's rule for d = 1). Where
// no row is free, b is where the bound rows' rays meet, improved to the gap-minimising b. Where
// the pair steps crawl, Newton's finish (newton_finish.hpp). Private to the SMO solver.

#include "bias_steering.hpp"
#include "newton_finish.hpp"
#include "sphere_scan.hpp"

#include <array>
#include <vector>

namespace rigdrive::svr::detail {

class SphereSelection final : public BiasSteering {
 public:
  SphereSelection(SmoState& state, double tolerance, const RefusedPairs& refused);
  double select(WorkingPair& pair) override;
  void update_gradient(const float* Ki, const float* Kj, const double* delta) override;
  void remeasure() override { scan_.valid = false; }
  Rescue on_crawl(std::int64_t crawl, std::int64_t iteration) override;
  Rescue rescue() override;
  std::int64_t newton_finishes() const override { return newton_.finishes(); }

 private:
  double select_by_scan(WorkingPair& pair);
  double select_without_free_rows(double scan_gap, WorkingPair& pair);
  double free_point_mean(std::vector<double>& b) const;
  bool bound_rays_meeting_point(std::vector<double>& b) const;
  double optimality_set(Index i, double* base, double* ray) const;
  bool make_tangent(Index i) override;

  SphereScan scan_;
  std::array<std::vector<double>, 2> set_scratch_;
  NewtonFinish newton_;
};

}  // namespace rigdrive::svr::detail
