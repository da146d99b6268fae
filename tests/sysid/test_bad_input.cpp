// Bad input must stop the identification with a message that names the problem.

#include "plants.hpp"

#include "rigdrive/sysid/identify.hpp"

#include <gtest/gtest.h>

#include <limits>

using namespace rigdrive;
using namespace rigdrive::sysid;
using namespace rigdrive::sysid::testing;

namespace {

IdentifyOptions small(RegularizerKind kind = RegularizerKind::None, double gamma = 0.0) {
  IdentifyOptions o;
  o.kmin = -5;
  o.kmax = 5;
  o.regularizer.kind = kind;
  o.gamma = gamma;
  return o;
}

template <class E = std::invalid_argument>
std::string message_of(const signal::TimeHistory& d, const signal::TimeHistory& r, const IdentifyOptions& o) {
  try {
    identify_inverse_fir(d, r, o);
  } catch (const E& e) {
    return e.what();
  }
  ADD_FAILURE() << "no exception";
  return "";
}

}  // namespace

TEST(InverseFirBadInput, LengthsAndRatesMustMatch) {
  const auto d = history(white_noise(400, 2, 1));
  EXPECT_NE(message_of(d, history(white_noise(399, 2, 2)), small()).find("lengths differ"), std::string::npos);
  EXPECT_NE(message_of(d, history(white_noise(400, 2, 2), 200.0), small()).find("sample rates differ"),
            std::string::npos);
}

TEST(InverseFirBadInput, NonFiniteSamplesAreNamed) {
  Eigen::MatrixXd r = white_noise(400, 2, 2);
  r(123, 1) = std::numeric_limits<double>::quiet_NaN();
  const std::string msg = message_of(history(white_noise(400, 2, 1)), history(r, 100.0, "RSP"), small());
  EXPECT_NE(msg.find("'RSP2'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("NaN at sample 123"), std::string::npos) << msg;
  Eigen::MatrixXd d = white_noise(400, 2, 1);
  d(7, 0) = std::numeric_limits<double>::infinity();
  EXPECT_NE(message_of(history(d), history(white_noise(400, 2, 2)), small()).find("Inf at sample 7"),
            std::string::npos);
}

TEST(InverseFirBadInput, TooFewSamplesForTheTaps) {
  // 2 responses x 11 taps = 22 unknowns per drive, 21 samples.
  const std::string msg = message_of(history(white_noise(21, 2, 1)), history(white_noise(21, 2, 2)), small());
  EXPECT_NE(msg.find("too few samples"), std::string::npos) << msg;
  IdentifyOptions o = small();
  o.holdout_fraction = 0.5;  // 40 samples leave 20 to train on
  EXPECT_NE(message_of(history(white_noise(40, 2, 1)), history(white_noise(40, 2, 2)), o).find("too few"),
            std::string::npos);
}

TEST(InverseFirBadInput, SingularSystemSuggestsARegularizer) {
  // The second response is the first one scaled: no data tell their taps apart.
  Eigen::MatrixXd r = white_noise(400, 2, 2);
  r.col(1) = 3.0 * r.col(0);
  const auto d = history(white_noise(400, 2, 1));
  const std::string msg = message_of<SingularSystemError>(d, history(r), small());
  EXPECT_NE(msg.find("singular"), std::string::npos) << msg;
  EXPECT_NE(msg.find("--reg ridge"), std::string::npos) << msg;
  // With a preference it is well posed again.
  EXPECT_NO_THROW(identify_inverse_fir(d, history(r), small(RegularizerKind::Ridge, 1.0)));
}

TEST(InverseFirBadInput, ImpossibleParameters) {
  const auto d = history(white_noise(400, 2, 1));
  const auto r = history(white_noise(400, 2, 2));
  IdentifyOptions o = small(RegularizerKind::TimeDecay, 1.0);
  o.regularizer.mu = 1.5;
  EXPECT_NE(message_of(d, r, o).find("mu must lie in (0, 1)"), std::string::npos);
  o = small(RegularizerKind::Band, 1.0);
  o.regularizer.f_low_hz = 1.0;
  o.regularizer.f_up_hz = 80.0;  // Nyquist is 50 Hz
  EXPECT_NE(message_of(d, r, o).find("Nyquist"), std::string::npos);
  o.regularizer.f_up_hz = 0.5;
  EXPECT_NE(message_of(d, r, o).find("must be above f_low"), std::string::npos);
  o = small();
  o.kmin = 3;
  o.kmax = 2;
  EXPECT_NE(message_of(d, r, o).find("kmin"), std::string::npos);
  o = small(RegularizerKind::None, 2.0);
  EXPECT_NE(message_of(d, r, o).find("regularizer is 'none'"), std::string::npos);
  o = small(RegularizerKind::Ridge, -1.0);
  EXPECT_NE(message_of(d, r, o).find("gamma must be"), std::string::npos);
  o = small();
  o.holdout_fraction = 0.95;
  EXPECT_NE(message_of(d, r, o).find("held-out"), std::string::npos);
  Eigen::MatrixXd dead = white_noise(400, 2, 2);
  dead.col(0).setZero();
  EXPECT_NE(message_of(d, history(dead), small()).find("is zero"), std::string::npos);
}

TEST(Regularizer, ParseAndDescribe) {
  EXPECT_EQ(parse_regularizer_kind("decay"), RegularizerKind::TimeDecay);
  EXPECT_THROW(parse_regularizer_kind("lasso"), std::invalid_argument);
  Regularizer reg;
  reg.kind = RegularizerKind::TimeDecay;
  // Paper's example: mu = 0.1 at k_s = 400 -> k_c = 400 / ln 10.
  EXPECT_NEAR(decay_time_constant(reg), 400.0 / std::log(10.0), 1e-12);
  const Eigen::MatrixXd q = lag_penalty(reg, -400, 400, 204.8);
  EXPECT_NEAR(q(0, 0), 100.0, 1e-9);      // lag -400: 1 / mu^2
  EXPECT_NEAR(q(400, 400), 1.0, 1e-15);  // lag 0
  EXPECT_NE(describe(reg).find("k_c=173.7"), std::string::npos) << describe(reg);
}
