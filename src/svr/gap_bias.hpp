#pragma once
// The bias that minimises the optimality gap. Any b certifies: the gap 2 max_i dist(b, S_i)
// (bias_set.hpp) is an upper bound on how far the dual is from optimal for every b, and the
// certificate is only as good as the b it is measured from. For p = 2 the mean of the free rows'
// points is good enough; for p = 1 and infinity the sets S_i are faces and boxes, and the
// per-output averages (first_order.hpp) can sit up to twice as far from the worst set as the best b
// does (for points: the mean of a cloud against the centre of its smallest enclosing ball).
//
// h(b) = max_i dist(b, S_i) is convex (a maximum of distances to convex sets) and 1-Lipschitz, in
// d variables, d = the number of outputs (a few). It is minimised by the ellipsoid method, which
// needs nothing but h and one subgradient per evaluation (the unit vector from the worst row's
// projection to b), converges for every convex h at a rate set by d alone (not by the number of
// rows or by how the sets meet), and yields a lower bound on the minimum as it goes, so the
// caller learns both a better b and whether any b in the region could certify. Private to the
// solver.

#include <Eigen/Core>

#include <functional>

namespace rigdrive::svr::detail {

// h(b), and a subgradient of h at b written to `subgradient` (d entries; zero where h(b) = 0).
using WorstDistance = std::function<double(const double* b, double* subgradient)>;

struct GapBiasResult {
  double worst = 0;        // h at the b returned: the smallest value seen
  double lower_bound = 0;  // no b in the starting ball has h below this
  int evaluations = 0;
};

// Minimises h over the ball of `radius` around b (b in: the start; out: the best b found; the
// method may leave the ball, and whatever it returns is a b with h = worst). Stops when
// worst - lower_bound <= relative_accuracy * worst, when worst <= good_enough, when
// lower_bound > hopeless (no b in the ball gets below it), or after max_evaluations.
GapBiasResult minimise_worst_distance(const WorstDistance& h, Eigen::Index d, double radius, double* b,
                                      double relative_accuracy, double good_enough, double hopeless,
                                      int max_evaluations);

}  // namespace rigdrive::svr::detail
