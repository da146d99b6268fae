// observe-adapt's growing training set (control::TrainingSet): the warm start it hands the SMO
// survives the drop of an old record and leads to the optimum a cold start reaches, and psi's C
// and epsilon, when chosen by held-out error, are the best of the grid and then used.

#include "rigdrive/control/composite.hpp"
#include "rigdrive/control/psi_selection.hpp"
#include "rigdrive/signal/excitation.hpp"

#include <gtest/gtest.h>

#include <random>
#include <string>
#include <vector>

using namespace rigdrive;
using signal::TimeHistory;

namespace {

TimeHistory record(std::uint64_t seed) {
  signal::ExcitationSpec s;
  s.duration_s = 5.0;
  s.seed = seed;
  return signal::generate_excitation(s);
}

// A drive that Hinv = 2 I leaves a nonlinear residual in: 2 r + 0.3 tanh(3 r) per channel.
TimeHistory drive_of(const TimeHistory& response) {
  TimeHistory d = response;
  d.data() = 2.0 * response.data().array() + 0.3 * (3.0 * response.data().array()).tanh();
  return d;
}

control::NonlinearOptions small_set() {
  control::NonlinearOptions o;
  o.window = {.first_lag = -2, .last_lag = 2, .stride = 1};
  o.points_per_record = 100;
  o.max_points = 300;  // D_0 150, then 250, then a drop at every record
  o.svr.C = 1.0;
  o.svr.epsilon = 0.1;
  return o;
}

}  // namespace

TEST(TrainingSetWarmStart, TheWarmStartSurvivesADropAndReachesTheColdOptimum) {
  const sysid::InverseFir hinv(0, {2.0 * Eigen::MatrixXd::Identity(2, 2)}, 204.8);
  control::NonlinearOptions keep = small_set(), cold = small_set();
  cold.warm_start_across_drops = false;
  control::TrainingSet a(keep), b(cold);
  std::vector<std::string> log_a, log_b;
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    const TimeHistory r = record(seed);
    a.add_record(hinv, drive_of(r), r, seed == 1);
    b.add_record(hinv, drive_of(r), r, seed == 1);
    a.train([&](const std::string& s) { log_a.push_back(s); });
    b.train([&](const std::string& s) { log_b.push_back(s); });
    ASSERT_EQ(a.size(), b.size());
    ASSERT_TRUE(a.last_report().converged && b.last_report().converged) << "record " << seed;
    // Same set, same problem: the same optimum to the solver's tolerance.
    EXPECT_NEAR(a.last_report().dual_objective, b.last_report().dual_objective, 1e-3 * std::abs(b.last_report().dual_objective))
        << "record " << seed;
    EXPECT_NEAR(a.last_report().gamma.colwise().sum().cwiseAbs().maxCoeff(), 0.0, 1e-9);
  }
  ASSERT_EQ(a.size(), 250);  // records 3, 4 and 5 each dropped the oldest iteration record
  for (std::size_t t = 1; t < log_a.size(); ++t) EXPECT_NE(log_a[t].find("(warm start)"), std::string::npos) << log_a[t];
  for (std::size_t t = 2; t < log_b.size(); ++t) EXPECT_EQ(log_b[t].find("(warm start)"), std::string::npos) << log_b[t];
}

TEST(PsiSelection, TheChoiceIsTheGridsLeastHeldOutErrorAndTheSetTrainsWithIt) {
  std::mt19937 rng(3);
  std::normal_distribution<double> nd(0.0, 1.0);
  Eigen::MatrixXd x(400, 3), y(400, 2);
  for (Eigen::Index i = 0; i < x.rows(); ++i) {
    for (Eigen::Index c = 0; c < 3; ++c) x(i, c) = nd(rng);
    y(i, 0) = std::sin(x(i, 0)) + 0.4 * nd(rng);  // noise well beyond the narrowest tube
    y(i, 1) = x(i, 1) * x(i, 2) + 0.4 * nd(rng);
  }
  control::PsiSelectionOptions so;
  so.enabled = true;
  so.C_grid = {0.3, 3.0};
  so.epsilon_grid = {0.02, 0.2, 0.6};
  so.blocks = 20;
  const control::PsiSelection s = control::select_psi_parameters(x, y, svr::TrainOptions{}, so);
  ASSERT_EQ(s.candidates.size(), 6u);
  const control::PsiCandidate* best = &s.candidates[0];
  for (const auto& c : s.candidates) {
    EXPECT_GT(c.holdout_rms, 0.0);
    if (c.holdout_rms < best->holdout_rms) best = &c;
  }
  EXPECT_EQ(s.C, best->C);
  EXPECT_EQ(s.epsilon, best->epsilon);
  // A wider tube keeps fewer support vectors (same C).
  EXPECT_LT(s.candidates[2].support_vectors, s.candidates[0].support_vectors);
  EXPECT_GT(s.zero_rms, 0.0);
  EXPECT_NE(s.describe().find("held-out"), std::string::npos);

  // The set chooses on its first training and keeps the choice for the later ones.
  const sysid::InverseFir hinv(0, {2.0 * Eigen::MatrixXd::Identity(2, 2)}, 204.8);
  control::NonlinearOptions o = small_set();
  o.select = so;
  control::TrainingSet set(o);
  const TimeHistory r1 = record(1), r2 = record(2);
  set.add_record(hinv, drive_of(r1), r1, true);
  const control::NonlinearPart psi0 = set.train();
  ASSERT_TRUE(set.selection().has_value());
  EXPECT_EQ(psi0.model.C, set.selection()->C);
  EXPECT_EQ(psi0.model.epsilon, set.selection()->epsilon);
  const double chosen = set.selection()->seconds;
  set.add_record(hinv, drive_of(r2), r2, false);
  const control::NonlinearPart psi1 = set.train();
  EXPECT_EQ(psi1.model.epsilon, set.selection()->epsilon);
  EXPECT_EQ(set.selection()->seconds, chosen);  // not chosen again
}

TEST(PsiSelection, BadGridsAndTooFewPointsAreRefusedWithTheReason) {
  const Eigen::MatrixXd x = Eigen::MatrixXd::Random(100, 2), y = Eigen::MatrixXd::Random(100, 1);
  control::PsiSelectionOptions so;
  so.C_grid = {};
  EXPECT_THROW(control::select_psi_parameters(x, y, {}, so), std::invalid_argument);
  so = {};
  so.epsilon_grid = {0.1, -0.1};
  try {
    control::select_psi_parameters(x, y, {}, so);
    ADD_FAILURE() << "a negative epsilon was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("epsilon"), std::string::npos) << e.what();
  }
  so = {};
  so.holdout_fraction = 0.9;
  EXPECT_THROW(control::select_psi_parameters(x, y, {}, so), std::invalid_argument);
  EXPECT_THROW(control::select_psi_parameters(x.topRows(10), y.topRows(10), {}, {}), std::invalid_argument);
}
