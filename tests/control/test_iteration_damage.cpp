// The damage ratio every iteration step carries, and the stopping rule's damage band, on a rig
// whose every response is a known fraction of the desired one: a static gain rig and an inverse
// 30 % short, so response_i = (1 - 0.3^(i+1)) a and the damage ratio is (1 - 0.3^(i+1))^b.

#include "rigdrive/control/iteration.hpp"
#include "rigdrive/signal/excitation.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace rigdrive;
using signal::TimeHistory;

namespace {

class GainRig : public control::Rig {
 public:
  static constexpr double gain = 2.0;
  TimeHistory play(const TimeHistory& drive) override {
    TimeHistory r(signal::numbered_channels(2, "m/s^2", "ACC"), drive.sample_rate(), drive.samples());
    r.data() = gain * drive.data();
    return r;
  }
  Eigen::Index drive_channels() const override { return 2; }
  Eigen::Index response_channels() const override { return 2; }
  double sample_rate() const override { return 204.8; }
  std::string describe() const override { return "static gain test rig"; }
};

control::InverseFn short_inverse() {
  return [](const TimeHistory& response) {
    TimeHistory d(signal::numbered_channels(2, "m", "DRIVE"), response.sample_rate(), response.samples());
    d.data() = (0.7 / GainRig::gain) * response.data();
    return d;
  };
}

TimeHistory target() {
  signal::ExcitationSpec s;
  s.duration_s = 10.0;
  s.f_low_hz = 1.0;
  s.f_high_hz = 30.0;
  s.seed = 9;
  s.start_level = s.end_level = 1.0;
  s.unit = "m/s^2";
  return signal::generate_excitation(s);
}

}  // namespace

TEST(IterationDamage, StepsCarryTheDamageRatioInClosedForm) {
  GainRig rig;
  control::LinearIteration strategy(short_inverse());
  control::IterationOptions opt;
  opt.tau = 0.01;
  opt.max_iterations = 3;
  const auto result = control::iterate(rig, strategy, target(), opt);
  ASSERT_EQ(result.steps.size(), 4u);
  for (const auto& s : result.steps) {
    const double scale = 1.0 - std::pow(0.3, s.iteration + 1);
    EXPECT_EQ(s.damage_exponent, 5.0);
    ASSERT_EQ(s.damage_ratio.size(), 2);
    for (Eigen::Index c = 0; c < 2; ++c) {
      EXPECT_NEAR(s.error_ratio[c], 1.0 - scale, 1e-9);
      EXPECT_NEAR(s.damage_ratio[c], std::pow(scale, 5.0), 1e-9) << "iteration " << s.iteration;
    }
  }
}

// m_i <= 0.1 from iteration 1 (m = 0.09), but the damage ratio at b = 5 reaches 0.9 only at
// iteration 3 (0.9919^5 = 0.960; iteration 2 gives 0.973^5 = 0.872).
TEST(IterationDamage, ADamageBandKeepsIteratingPastTau) {
  const TimeHistory a = target();
  GainRig rig;
  control::IterationOptions opt;
  opt.tau = 0.1;
  opt.max_iterations = 10;
  control::LinearIteration plain(short_inverse());
  const auto without = control::iterate(rig, plain, a, opt);
  EXPECT_TRUE(without.converged);
  EXPECT_EQ(without.steps.size(), 2u) << without.stop_reason;

  opt.damage_band = std::pair{0.9, 1.1};
  control::LinearIteration banded(short_inverse());
  const auto with = control::iterate(rig, banded, a, opt);
  EXPECT_TRUE(with.converged);
  EXPECT_EQ(with.steps.size(), 4u) << with.stop_reason;
  EXPECT_NE(with.stop_reason.find("damage ratio"), std::string::npos) << with.stop_reason;

  // At b = 3 the band is reached one iteration sooner (0.973^3 = 0.921).
  opt.damage_exponent = 3.0;
  control::LinearIteration softer(short_inverse());
  EXPECT_EQ(control::iterate(rig, softer, a, opt).steps.size(), 3u);

  opt.damage_band = std::pair{1.2, 1.1};
  control::LinearIteration bad(short_inverse());
  EXPECT_THROW(control::iterate(rig, bad, a, opt), std::invalid_argument);
}
