// Rainflow counting, pseudo-damage and level crossings: held to ASTM E1049-85's worked example,
// to loads whose counts are known in closed form, and to an independent count written from the
// standard in numpy (rainflow_reference.py) on random loads.
#include "rigdrive/signal/crossings.hpp"
#include "rigdrive/signal/damage.hpp"
#include "rigdrive/signal/rainflow.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <numbers>
#include <random>
#include <string>
#include <tuple>

using namespace rigdrive::signal;

namespace {

Eigen::VectorXd vec(std::initializer_list<double> v) {
  Eigen::VectorXd x(static_cast<Eigen::Index>(v.size()));
  Eigen::Index i = 0;
  for (const double d : v) x[i++] = d;
  return x;
}

// Cycles summed by range (ranges rounded to 1e-9), the form the standard tabulates.
std::map<double, double> by_range(const std::vector<RainflowCycle>& cycles) {
  std::map<double, double> t;
  for (const auto& c : cycles) t[std::round(c.range * 1e9) / 1e9] += c.count;
  return t;
}

// n periods of A sin(2 pi k / per), closed by the final 0: with per a multiple of 4, peaks and
// valleys fall on samples.
Eigen::VectorXd sine(double amplitude, int periods, int per = 20) {
  Eigen::VectorXd x(per * periods + 1);
  for (Eigen::Index k = 0; k < x.size(); ++k) {
    x[k] = amplitude * std::sin(2.0 * std::numbers::pi * static_cast<double>(k % per) / per);
  }
  return x;
}

}  // namespace

// ASTM E1049-85, Fig. 6 (5.4.4): the load history -2, 1, -3, 5, -1, 3, -4, 4, -2.
TEST(Rainflow, TheStandardsWorkedExample) {
  const Eigen::VectorXd x = vec({-2, 1, -3, 5, -1, 3, -4, 4, -2});
  const auto t = by_range(rainflow(x));
  const std::map<double, double> astm = {{3, 0.5}, {4, 1.5}, {6, 0.5}, {8, 1.0}, {9, 0.5}};
  EXPECT_EQ(t, astm);
  EXPECT_DOUBLE_EQ(cycle_count(rainflow(x)), 4.0);
  // The standard's 5.4.5 (repeating history, Fig. 7): 3, 4, 7 and 9 once each.
  const auto rep = by_range(rainflow(x, {.gate = 0.0, .residue = RainflowResidue::Repeated}));
  const std::map<double, double> astm_rep = {{3, 1.0}, {4, 1.0}, {7, 1.0}, {9, 1.0}};
  EXPECT_EQ(rep, astm_rep);
}

TEST(Rainflow, TurningPointsMergePlateausAndKeepTheEnds) {
  const auto tp = turning_points(vec({0, 1, 1, 2, 2, 1, 0, 0, 3, 3}));
  EXPECT_EQ(tp, (std::vector<double>{0, 2, 0, 3}));
  EXPECT_EQ(turning_points(vec({4})), (std::vector<double>{4}));
  EXPECT_TRUE(turning_points(Eigen::VectorXd()).empty());
  EXPECT_TRUE(rainflow(vec({4, 4, 4})).empty());
  EXPECT_THROW(turning_points(vec({0, NAN, 1})), std::invalid_argument);
  EXPECT_THROW(turning_points(vec({0, 1}), -1.0), std::invalid_argument);
}

// N periods of range 2A: N - 1/2 cycles of 2A plus the rise out of 0 and the fall back to it
// (two half cycles of A); repeated, exactly N cycles of 2A.
TEST(Rainflow, SineCountsAndDamageInClosedForm) {
  const double a = 0.7;
  const int n = 25;
  const Eigen::VectorXd x = sine(a, n);
  const auto t = by_range(rainflow(x));
  ASSERT_EQ(t.size(), 2u);
  EXPECT_DOUBLE_EQ(t.at(std::round(2 * a * 1e9) / 1e9), n - 0.5);
  EXPECT_DOUBLE_EQ(t.at(std::round(a * 1e9) / 1e9), 1.0);
  const auto rep = rainflow(x, {.gate = 0.0, .residue = RainflowResidue::Repeated});
  const auto trep = by_range(rep);
  ASSERT_EQ(trep.size(), 1u);
  EXPECT_DOUBLE_EQ(trep.begin()->second, n);
  for (const auto& c : rep) EXPECT_NEAR(c.mean, 0.0, 1e-12);
  const Eigen::VectorXd d = pseudo_damage(rep, default_damage_exponents());
  for (Eigen::Index e = 0; e < 3; ++e) {
    const double b = default_damage_exponents()[static_cast<std::size_t>(e)];
    EXPECT_NEAR(d[e], n * std::pow(2 * a, b), 1e-9 * d[e]);
  }
}

// n1 cycles at A1 then n2 at A2, played repeatedly: n1 cycles of 2 A1 and n2 of 2 A2, and
// D = n1 (2 A1)^b + n2 (2 A2)^b. Twice the amplitude is 2^b the damage.
TEST(Rainflow, TwoLevelBlockLoad) {
  const double a1 = 2.0, a2 = 0.5;
  const int n1 = 10, n2 = 40;
  const Eigen::VectorXd first = sine(a1, n1), second = sine(a2, n2);
  Eigen::VectorXd x(first.size() + second.size());
  x << first, second;  // the 0 that ends the first block and starts the second is one plateau
  const auto cycles = rainflow(x, {.gate = 0.0, .residue = RainflowResidue::Repeated});
  const auto t = by_range(cycles);
  ASSERT_EQ(t.size(), 2u);
  EXPECT_DOUBLE_EQ(t.at(2 * a1), n1);
  EXPECT_DOUBLE_EQ(t.at(2 * a2), n2);
  const Eigen::VectorXd d = pseudo_damage(cycles, {3.0, 5.0});
  EXPECT_NEAR(d[0], n1 * std::pow(2 * a1, 3) + n2 * std::pow(2 * a2, 3), 1e-9 * d[0]);
  EXPECT_NEAR(d[1], n1 * std::pow(2 * a1, 5) + n2 * std::pow(2 * a2, 5), 1e-9 * d[1]);
  Eigen::MatrixXd both(x.size(), 2);
  both << x, 2.0 * x;
  const Eigen::MatrixXd r = damage_ratio(both.leftCols(1), both.rightCols(1), {3.0, 5.0, 8.0});
  EXPECT_NEAR(r(0, 0), 8.0, 1e-9);
  EXPECT_NEAR(r(1, 0), 32.0, 1e-9);
  EXPECT_NEAR(r(2, 0), 256.0, 1e-9);
  const RangeHistogram h = range_histogram(cycles, vec({0, 1.5, 3, 4}));
  EXPECT_EQ(h.counts, vec({n2, 0, n1}));
}

// The gate takes out ripple smaller than itself and nothing else: a sine with a 1 % ripple
// counts as the sine alone once the gate is above the ripple's range.
TEST(Rainflow, HysteresisGateDropsSmallReversalsOnly) {
  const double a = 1.0;
  const int n = 12;
  Eigen::VectorXd x = sine(a, n, 200);
  Eigen::VectorXd ripple(x.size());
  for (Eigen::Index k = 0; k < x.size(); ++k) ripple[k] = (k % 2 ? 0.01 : -0.01);
  const auto plain = by_range(rainflow(x, {.gate = 0.0, .residue = RainflowResidue::Repeated}));
  const auto noisy = rainflow(x + ripple, {.gate = 0.0, .residue = RainflowResidue::Repeated});
  EXPECT_GT(cycle_count(noisy), 5 * n);  // the ripple counts when nothing gates it
  const auto gated = rainflow(x + ripple, {.gate = 0.05, .residue = RainflowResidue::Repeated});
  EXPECT_DOUBLE_EQ(cycle_count(gated), n);
  for (const auto& c : gated) EXPECT_NEAR(c.range, 2 * a, 0.021);
  EXPECT_EQ(by_range(rainflow(x, {.gate = 0.05, .residue = RainflowResidue::Repeated})), plain);
}

TEST(LevelCrossings, SineCrossesEveryInnerLevelOncePerPeriod) {
  const Eigen::VectorXd x = sine(1.0, 7);
  const Eigen::VectorXd levels = crossing_levels(-0.9, 0.9, 7);
  EXPECT_EQ(level_crossings(x, levels), Eigen::VectorXd::Constant(7, 7.0).eval());
  // Above the peaks nothing crosses; 0.5 is crossed by the first rise out of 0 and by the six
  // rises from -1 to +1 (the last rise, from -1 back to 0, stops below it).
  EXPECT_EQ(level_crossings(x, vec({1.5, 0.5}))[0], 0.0);
  EXPECT_EQ(level_crossings(x, vec({1.5, 0.5}))[1], 7.0);
  EXPECT_THROW(crossing_levels(1.0, 0.0, 3), std::invalid_argument);
  EXPECT_THROW(range_histogram({}, vec({1.0, 1.0})), std::invalid_argument);
}

TEST(PseudoDamage, ExponentListsAndBadInput) {
  EXPECT_EQ(parse_damage_exponents("3,5,8"), (std::vector<double>{3, 5, 8}));
  EXPECT_EQ(parse_damage_exponents("4.5"), (std::vector<double>{4.5}));
  for (const char* bad : {"", "3,,5", "3,x", "-1", "0", "3,5,"}) {
    EXPECT_THROW(parse_damage_exponents(bad), std::invalid_argument) << bad;
  }
  EXPECT_THROW(pseudo_damage(std::vector<RainflowCycle>{}, {0.0}), std::invalid_argument);
  EXPECT_THROW(damage_ratio(Eigen::MatrixXd::Zero(4, 2), Eigen::MatrixXd::Zero(4, 1), {3.0}), std::invalid_argument);
  // No cycles in either: ratio 1; cycles only in the achieved: infinite.
  const Eigen::MatrixXd flat = Eigen::MatrixXd::Zero(10, 1);
  Eigen::MatrixXd moving = flat;
  moving(5, 0) = 1.0;
  EXPECT_EQ(damage_ratio(flat, flat, {3.0})(0, 0), 1.0);
  EXPECT_TRUE(std::isinf(damage_ratio(flat, moving, {3.0})(0, 0)));
}

// Random loads (white noise, a random walk, a coarse quantized one with ties and plateaus)
// against numpy's count from the standard: the same cycles, one by one, with the same means,
// and the same up-crossings of every level.
TEST(RainflowAgainstNumpy, RandomLoadsCountTheSame) {
  std::mt19937_64 rng(20);
  std::normal_distribution<double> g;
  const std::string dir = ::testing::TempDir();
  for (int kind = 0; kind < 3; ++kind) {
    Eigen::VectorXd x(5000);
    double walk = 0.0;
    for (Eigen::Index k = 0; k < x.size(); ++k) {
      walk += g(rng);
      x[k] = kind == 0 ? g(rng) : kind == 1 ? walk : std::round(3.0 * g(rng));
    }
    const Eigen::VectorXd levels = crossing_levels(x.minCoeff(), x.maxCoeff(), 21);
    const std::string in = dir + "/rf_in.f64", lv = dir + "/rf_levels.f64", out = dir + "/rf_out.f64";
    std::ofstream(in, std::ios::binary).write(reinterpret_cast<const char*>(x.data()), x.size() * 8);
    std::ofstream(lv, std::ios::binary).write(reinterpret_cast<const char*>(levels.data()), levels.size() * 8);
    const std::string cmd = std::string(RIGDRIVE_SYSTEM_PYTHON) + " " + RIGDRIVE_TEST_SCRIPTS_DIR +
                            "/rainflow_reference.py " + in + " " + out + " " + lv;
    ASSERT_EQ(std::system(cmd.c_str()), 0) << "numpy reference failed: " << cmd;
    std::ifstream f(out, std::ios::binary);
    auto read = [&f] {
      double v = 0.0;
      f.read(reinterpret_cast<char*>(&v), 8);
      return v;
    };
    for (const auto residue : {RainflowResidue::HalfCycles, RainflowResidue::Repeated}) {
      auto ours = rainflow(x, {.gate = 0.0, .residue = residue});
      std::vector<std::tuple<double, double, double>> a, b;
      for (const auto& c : ours) a.emplace_back(c.range, c.mean, c.count);
      std::sort(a.begin(), a.end());
      const auto rows = static_cast<std::size_t>(read());
      for (std::size_t i = 0; i < rows; ++i) {
        const double r = read(), m = read(), n = read();
        b.emplace_back(r, m, n);
      }
      ASSERT_TRUE(f.good());
      ASSERT_EQ(a.size(), b.size()) << "kind " << kind << " residue " << static_cast<int>(residue);
      EXPECT_EQ(a, b) << "kind " << kind << " residue " << static_cast<int>(residue);
      EXPECT_GT(a.size(), 1000u);
    }
    Eigen::VectorXd theirs(levels.size());
    for (Eigen::Index l = 0; l < levels.size(); ++l) theirs[l] = read();
    ASSERT_TRUE(f.good());
    EXPECT_EQ(level_crossings(x, levels), theirs) << "kind " << kind;
  }
}
