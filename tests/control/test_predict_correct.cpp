// Predict-correct with a given linear correction (the forward-model solve in a campaign,
// limits/forward_correction.hpp): the correction replaces Hinv * e, sees exactly the error the
// best drive left, and its result is added as it is (the nonlinear term only when psi is trained).

#include "rigdrive/control/composite.hpp"
#include "rigdrive/control/strategies.hpp"
#include "rigdrive/signal/excitation.hpp"

#include <gtest/gtest.h>

using namespace rigdrive;
using signal::TimeHistory;

namespace {

TimeHistory record(std::uint64_t seed, const std::string& unit) {
  signal::ExcitationSpec s;
  s.duration_s = 5.0;
  s.seed = seed;
  s.unit = unit;
  return signal::generate_excitation(s);
}

}  // namespace

TEST(PredictCorrect, AGivenLinearCorrectionReplacesHinvAndSeesTheError) {
  // Hinv = 2 I at lag 0: the composite's own correction would be 2 e.
  control::CompositeInverse composite(sysid::InverseFir(0, {2.0 * Eigen::MatrixXd::Identity(2, 2)}, 204.8));
  const TimeHistory desired = record(1, "m/s^2"), response = record(2, "m/s^2"), best = record(3, "m");
  TimeHistory seen;
  control::PredictCorrect given(composite, {}, [&](const TimeHistory& e) {
    seen = e;
    TimeHistory c = e;
    c.data() *= -0.5;
    return c;
  }, "predict-correct-forward");
  EXPECT_EQ(given.name(), "predict-correct-forward");
  EXPECT_EQ(given.first_drive(desired).data(), composite.drive_for(desired).data());
  const TimeHistory next = given.propose(desired, best, response);
  const Eigen::MatrixXd e = desired.data() - response.data();
  EXPECT_EQ(seen.data(), e);
  EXPECT_TRUE(next.data().isApprox(best.data() - 0.5 * e, 1e-15));

  control::PredictCorrect own(composite);
  EXPECT_EQ(own.name(), "predict-correct");
  EXPECT_TRUE(own.propose(desired, best, response).data().isApprox(best.data() + 2.0 * e, 1e-15));

  // A correction of the wrong shape is refused, not added.
  control::PredictCorrect wrong(composite, {}, [](const TimeHistory& err) { return err.select_channels({0}); });
  EXPECT_THROW(wrong.propose(desired, best, response), std::runtime_error);
}
