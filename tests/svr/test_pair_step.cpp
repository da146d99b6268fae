// The SMO pair subproblem for p = 2 (svr/pair_step.hpp, solved in the plane of c and s by
// svr/pair_plane.hpp) against searches of its own: the objective is convex, so for d = 2 a grid
// over the lens refined around its best point (coarse to fine) finds the minimum independently;
// for d = 5 the Dykstra-like iteration (which p = 1 and infinity use) is the other method.
#include "svr/pair_step.hpp"

#include "svr/pair_plane.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

namespace rigdrive::svr::detail {
namespace {

// min of pair_objective over the lens |u| <= C, |s - u| <= C by a grid refined 10x per round,
// the first (+-2C around the start) covering the whole lens.
double grid_minimum(const PairProblem& p) {
  double cx = p.start[0], cy = p.start[1], h = p.C / 50, best = pair_objective(p, p.start);
  for (int round = 0; round < 9; ++round) {
    double bx = cx, by = cy;
    for (int a = -100; a <= 100; ++a) {
      for (int b = -100; b <= 100; ++b) {
        const double u[2] = {cx + a * h, cy + b * h};
        if (std::hypot(u[0], u[1]) > p.C || std::hypot(p.s[0] - u[0], p.s[1] - u[1]) > p.C) continue;
        const double f = pair_objective(p, u);
        if (f < best) {
          best = f;
          bx = u[0];
          by = u[1];
        }
      }
    }
    cx = bx;
    cy = by;
    h /= 10;
  }
  return best;
}

TEST(PairStep, GenericPairReachesTheGridMinimum) {
  const double c[2] = {0.9, -0.4}, s[2] = {0.3, 0.8}, start[2] = {0.1, 0.2};
  const PairProblem p{c, s, start, 2, 2.5, 0.15, 1.5, LossNorm::two};
  double u[2];
  const double decrease = solve_pair(p, u);
  const double best = pair_objective(p, start) - grid_minimum(p);
  ASSERT_GT(best, 1e-3);
  EXPECT_NEAR(decrease, best, 1e-9 * best);
}

// A row 2e-5 from zero (start) beside a partner on its ball (|s| = C - 1.5e-5; the linear kernel,
// d = 2, seed 5 of test_ipopt_agreement). The iterate sat at 0, on the soft threshold's kink,
// while the dual variables drifted by 1e-5 per iteration; after 5000 iterations 0 was worse than
// the start, the start was returned and the decrease was 0 where the grid finds 3.7e-6.
TEST(PairStep, RowNearZeroBesideARowOnItsBall) {
  const double c[2] = {0.90757243205677196, 0.18775101207239459};
  const double s[2] = {-1.413188303889096, -0.5028471349665693};
  const double start[2] = {7.4592557127717285e-06, 2.2366026373177306e-05};
  const PairProblem p{c, s, start, 2, 0.76824397922702259, 0.15, 1.5, LossNorm::two};
  double u[2];
  const double decrease = solve_pair(p, u);
  const double best = pair_objective(p, start) - grid_minimum(p);
  ASSERT_GT(best, 3e-6);
  EXPECT_GT(decrease, 0.99 * best);
}

// Two rows on their balls, nearly parallel (|s| = 2C - 7e-5: a lens 7e-5 thick), the partner
// 1e-12 outside its ball by rounding (same run). The iteration converges as 1/k there: after 5000
// iterations x lay 1e-3 outside the partner's ball, the pull toward the start found nothing
// better and the decrease was 0. The grid (which cannot resolve the lens fully) finds 5.3e-4.
TEST(PairStep, ThinLensOfTwoRowsOnTheirBalls) {
  const double c[2] = {4.4332186834150509, 4.447348371921743};
  const double s[2] = {1.7868035966434794, 2.4097522617866964};
  const double start[2] = {0.88510296913019704, 1.2110296173244111};
  const PairProblem p{c, s, start, 2, 0.030760571579875773, 0.15, 1.5, LossNorm::two};
  double u[2];
  const double decrease = solve_pair(p, u);
  const double best = pair_objective(p, start) - grid_minimum(p);
  ASSERT_GT(best, 5e-4);
  EXPECT_GT(decrease, 0.99 * best);
  EXPECT_NEAR(decrease, pair_objective(p, start) - pair_objective(p, u), 1e-15);
  EXPECT_LE(std::hypot(u[0], u[1]), 1.5 * (1 + 1e-12));
  // The partner no farther out than the solver's rounding or the start (pair_step.cpp).
  EXPECT_LE(std::hypot(s[0] - u[0], s[1] - u[1]),
            std::max(1.5 * (1 + 1e-12), std::hypot(s[0] - start[0], s[1] - start[1])));
}

// Two rows on their balls, nearly antiparallel (|s| = 2.2e-3 C; bench_svr_smo, l = 2000, d = 2):
// a lens with thin corners, where the Dykstra-like iteration ran out its 5000 iterations 1.5e-6
// above the minimum that the plane solver (which solve_pair uses for p = 2) finds.
TEST(PairStep, NearlyAntiparallelRowsOnTheirBalls) {
  const double c[2] = {0.055838356968162049, -2.5894763248909944};
  const double s[2] = {-0.0021455201798228907, -0.00013458068115590471};
  const double start[2] = {0.06153052987632085, -0.99810520181649154};
  const PairProblem p{c, s, start, 2, 1.6118524074554443, 0.1, 1.0, LossNorm::two};
  double u[2];
  const double decrease = solve_pair(p, u);
  const double best = pair_objective(p, start) - grid_minimum(p);
  ASSERT_GT(best, 1e-3);
  EXPECT_GE(decrease, best - 1e-12);
  EXPECT_LE(std::hypot(u[0], u[1]), 1.0 * (1 + 1e-12));
  EXPECT_LE(std::hypot(s[0] - u[0], s[1] - u[1]), 1.0 * (1 + 1e-12));
}

// The plane solver (pair_plane.hpp) alone, d = 2: the grid's minimum on random pairs, one with c
// along s (c2 = 0) and one with s = 0.
// Two rows with (nearly) equal inputs: eta is floored at kTau = 1e-12 and c = G_i - (g_i - g_j) /
// eta lies 1e11 away, so pair_objective is ~1e9 and rounds by ~1e-6. The pair of rows 5361 and
// 4361 of a 6000-point psi training (rows of two plays at the same instant; one on its ball, one
// just inside) then stepped back and forth, each way judged a gain of one rounding unit, until
// the stall guard stopped the training. The decrease reported must be the true one, here taken
// from g_i - g_j directly (the change of F is (g_i - g_j).delta + eta/2 |delta|^2 + eps of the
// norms' change).
TEST(PairStep, EqualInputsReportTheTrueDecrease) {
  std::mt19937 rng(16);
  std::uniform_real_distribution<double> ang(-3.14159, 3.14159), len(0.0, 1.0), dg(-0.2, 0.2);
  const double eta = 1e-12, eps = 0.05, C = 1.0;
  double worst = 0;
  for (int trial = 0; trial < 200; ++trial) {
    // G_i on or near its ball, G_j as far from zero as the lens allows; g_i - g_j of the pair.
    const double ai = ang(rng), aj = ang(rng), ni = trial % 2 == 0 ? C : 1.0 - 1e-5 * len(rng), nj = C * len(rng);
    const double start[2] = {ni * std::cos(ai), ni * std::sin(ai)}, Gj[2] = {nj * std::cos(aj), nj * std::sin(aj)};
    const double w[2] = {dg(rng), dg(rng)};
    const double s[2] = {start[0] + Gj[0], start[1] + Gj[1]};
    const double c[2] = {start[0] - w[0] / eta, start[1] - w[1] / eta};
    const PairProblem p{c, s, start, 2, eta, eps, C, LossNorm::two};
    double u[2];
    const double decrease = solve_pair(p, u);
    const double du[2] = {u[0] - start[0], u[1] - start[1]};
    const double change = w[0] * du[0] + w[1] * du[1] + 0.5 * eta * (du[0] * du[0] + du[1] * du[1]) +
                          eps * (std::hypot(u[0], u[1]) - std::hypot(start[0], start[1]) +
                                 std::hypot(s[0] - u[0], s[1] - u[1]) - std::hypot(Gj[0], Gj[1]));
    EXPECT_GE(decrease, 0.0);
    worst = std::max(worst, std::abs(decrease + change));
  }
  EXPECT_LT(worst, 1e-12);
}

TEST(PairPlane, ReachesTheGridMinimum) {
  const double C = 1.5;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> U(-2.5, 2.5);
  for (int trial = 0; trial < 40; ++trial) {
    double c[2] = {U(rng), U(rng)}, s[2] = {U(rng), U(rng)}, start[2] = {0, 0};
    if (trial == 0) c[1] = c[0] * s[1] / s[0];  // c along s
    if (trial == 1) s[0] = s[1] = 0;
    if (std::hypot(s[0], s[1]) > 2 * C) continue;
    // a feasible start: the lens' centre s / 2
    start[0] = 0.5 * s[0];
    start[1] = 0.5 * s[1];
    const double eta = 0.05 + std::abs(U(rng)), eps = 0.3 * std::abs(U(rng));
    const PairProblem p{c, s, start, 2, eta, eps, C, LossNorm::two};
    double u[2];
    ASSERT_TRUE(solve_pair_in_plane(p, u));
    EXPECT_LE(std::hypot(u[0], u[1]), C * (1 + 1e-14)) << "trial " << trial;
    EXPECT_LE(std::hypot(s[0] - u[0], s[1] - u[1]), C * (1 + 1e-14)) << "trial " << trial;
    const double f = pair_objective(p, u), grid = grid_minimum(p);
    EXPECT_LE(f, grid + 1e-12 * (1 + std::abs(grid))) << "trial " << trial;
  }
}

// d = 5 against the Dykstra-like iteration where that converges (generic pairs): two independent
// methods, the same minimizer; and the minimizer lies in span{c, s}.
TEST(PairPlane, AgreesWithTheSplittingIterationInFiveDimensions) {
  const double C = 1.0;
  std::mt19937 rng(5);
  std::normal_distribution<double> N(0.0, 0.6);
  int compared = 0;
  for (int trial = 0; trial < 60; ++trial) {
    std::vector<double> c(5), s(5), start(5), u(5), z(5);
    for (int k = 0; k < 5; ++k) {
      c[k] = 2 * N(rng);
      s[k] = N(rng);
    }
    double sn = 0;
    for (double v : s) sn += v * v;
    if (std::sqrt(sn) > 1.9 * C) continue;
    for (int k = 0; k < 5; ++k) start[k] = 0.5 * s[k];
    const PairProblem p{c.data(), s.data(), start.data(), 5, 0.3 + std::abs(N(rng)), 0.2, C, LossNorm::two};
    u = solve_pair_by_splitting(p);
    ASSERT_TRUE(solve_pair_in_plane(p, z.data()));
    double diff = 0;
    for (int k = 0; k < 5; ++k) diff = std::max(diff, std::abs(u[k] - z[k]));
    EXPECT_LT(diff, 1e-8) << "trial " << trial;
    // The iteration's point may lie up to 1e-12 C outside the partner's ball (the rounding
    // pair_step.cpp allows), which buys it up to ~1e-12 of objective.
    EXPECT_LE(pair_objective(p, z.data()), pair_objective(p, u.data()) + 1e-11) << "trial " << trial;
    ++compared;
  }
  EXPECT_GT(compared, 30);
}

}  // namespace
}  // namespace rigdrive::svr::detail
