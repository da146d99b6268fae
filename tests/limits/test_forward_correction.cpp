// Predict-correct with the forward-model solve as its correction's linear part, against the same
// strategy correcting through the inverse FIR, on a rig where the inverse FIR struggles: more
// responses than actuators, and a target with a part no drive can produce. (On a square, nearly
// collinear rig with a reachable target both corrections converge alike: measured 0.0010 through
// Hinv vs 0.0012 through the forward solve after 4 iterations, so no claim is made there.) The rig
// is a known linear plant; both models are identified from its noise run (with 2 % sensor noise,
// as a real record has), the way a campaign does; the floor is the best any drive can do (the
// drive solve through the TRUE plant), computed independently of both iterations.

#include "limits_test_support.hpp"

#include "rigdrive/control/composite.hpp"
#include "rigdrive/control/iteration.hpp"
#include "rigdrive/control/strategies.hpp"
#include "rigdrive/limits/drive_solve.hpp"
#include "rigdrive/limits/forward_correction.hpp"
#include "rigdrive/signal/excitation.hpp"
#include "rigdrive/signal/metrics.hpp"
#include "rigdrive/sysid/identify.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <random>

using namespace rigdrive;
using namespace rigdrive::limits;
using namespace rigdrive::limits::testing;

namespace {

constexpr double kRate = 204.8;

// A linear rig that plays through a known forward FIR.
class PlantRig : public control::Rig {
 public:
  explicit PlantRig(ForwardModel plant) : plant_(std::move(plant)) {}
  signal::TimeHistory play(const signal::TimeHistory& drive) override {
    ++plays;
    return plant_.apply(drive);
  }
  Eigen::Index drive_channels() const override { return plant_.drives(); }
  Eigen::Index response_channels() const override { return plant_.responses(); }
  double sample_rate() const override { return plant_.sample_rate(); }
  std::string describe() const override { return "linear FIR plant"; }
  const ForwardModel& plant() const { return plant_; }
  int plays = 0;

 private:
  ForwardModel plant_;
};

// Band-limited noise, `level` +-3 sigma, one channel per `channels`.
signal::TimeHistory noise(Eigen::Index channels, double seconds, double level, std::uint64_t seed, double f_high = 40.0) {
  signal::ExcitationSpec s;
  s.channels = channels;
  s.duration_s = seconds;
  s.f_low_hz = 0.3;
  s.f_high_hz = f_high;
  s.start_level = s.end_level = level;
  s.taper_s = 0.5;
  s.seed = seed;
  return signal::generate_excitation(s);
}

struct Models {
  sysid::InverseFir inverse;
  ForwardModel forward;
};

// Hinv and H from one noise run of the rig, the response with 2 % sensor noise.
Models identify(PlantRig& rig) {
  const signal::TimeHistory drive = noise(rig.drive_channels(), 60.0, 0.03, 21);
  signal::TimeHistory response = rig.play(drive);
  std::mt19937 gen(5);
  std::normal_distribution<double> unit(0.0, 1.0);
  const Eigen::VectorXd rms = signal::rms(response.data());
  for (Eigen::Index c = 0; c < response.channels(); ++c) {
    for (Eigen::Index k = 0; k < response.samples(); ++k) response(k, c) += 0.02 * rms[c] * unit(gen);
  }
  sysid::IdentifyOptions id;
  id.kmin = -20;
  id.kmax = 40;
  id.regularizer.kind = sysid::RegularizerKind::Ridge;
  id.gamma = 1e-3;
  ForwardOptions fo;
  fo.max_lag = rig.plant().max_lag();
  fo.regularizer.kind = sysid::RegularizerKind::Ridge;
  fo.gamma = 1e-3;
  return {sysid::identify_inverse_fir(drive, response, id).model, identify_forward_fir(drive, response, fo).model};
}

double rms_of(const Eigen::VectorXd& m) { return std::sqrt(m.squaredNorm() / static_cast<double>(m.size())); }

struct Comparison {
  control::IterationResult inverse, forward;
  Eigen::VectorXd floor;  // per channel: the drive solve through the true plant
};

Comparison compare(PlantRig& rig, const signal::TimeHistory& target, int iterations) {
  const Models models = identify(rig);
  control::CompositeInverse composite(models.inverse);  // psi not trained: the linear part alone
  DriveSolveOptions solve;
  solve.lambda = 1e-5;
  control::PredictCorrect through_inverse(composite);
  control::PredictCorrect through_forward(composite, {}, forward_correction(models.forward, target, solve),
                                          "predict-correct-forward");
  EXPECT_EQ(through_forward.name(), "predict-correct-forward");
  control::IterationOptions it;
  it.max_iterations = iterations;
  it.tau = 1e-3;  // out of reach: every iteration plays
  Comparison c;
  c.inverse = control::iterate(rig, through_inverse, target, it);
  c.forward = control::iterate(rig, through_forward, target, it);
  solve.response_weights = signal::rms(target.data()).cwiseInverse();
  c.floor = solve_drive(rig.plant(), target, solve).predicted_error_ratio;
  return c;
}

void print(const char* rig, const Comparison& c) {
  std::printf("%s: RMS over channels of m_i per iteration (floor: the best drive through the true plant %.4f)\n", rig,
              rms_of(c.floor));
  for (std::size_t i = 0; i < std::max(c.inverse.steps.size(), c.forward.steps.size()); ++i) {
    std::printf("  %2zu  inverse FIR %.4f   forward solve %.4f\n", i,
                i < c.inverse.steps.size() ? rms_of(c.inverse.steps[i].error_ratio) : 0.0,
                i < c.forward.steps.size() ? rms_of(c.forward.steps[i].error_ratio) : 0.0);
  }
}

}  // namespace

TEST(ForwardCorrection, MoreResponsesThanActuatorsReachesTheLeastSquaresFloor) {
  // Two actuators, three responses; the target has a part no drive can produce (30 % of each
  // channel's RMS, independent between channels), as a road recording on a rig always has.
  PlantRig rig(resonant_rig(3, 2, 30));
  signal::TimeHistory target = rig.play(smooth_drive(1024, 2, kRate, 0.02, 7));
  const signal::TimeHistory unreachable = noise(3, static_cast<double>(target.samples()) / kRate, 1.0, 9, 10.0);
  const Eigen::VectorXd scale = 0.3 * signal::rms(target.data()).cwiseQuotient(signal::rms(unreachable.data()));
  target.data() += unreachable.data() * scale.asDiagonal();

  const Comparison c = compare(rig, target, 4);
  print("3 responses, 2 actuators", c);
  const double inverse = rms_of(c.inverse.best_step().error_ratio), forward = rms_of(c.forward.best_step().error_ratio);
  // The forward correction converges (m_i falls) to the floor within 1 % in one step ...
  EXPECT_LT(forward, 0.9 * rms_of(c.forward.steps.front().error_ratio));
  EXPECT_LT(rms_of(c.forward.steps.at(1).error_ratio), 1.01 * rms_of(c.floor));
  EXPECT_LT(forward, 1.01 * rms_of(c.floor));
  // ... where the inverse FIR's correction settles where Hinv * e = 0 (measured: 18 % above the
  // floor, and no longer moving after the first step).
  EXPECT_GT(inverse, 1.1 * forward);
  EXPECT_LT(std::abs(rms_of(c.inverse.steps.back().error_ratio) - rms_of(c.inverse.steps.at(1).error_ratio)), 0.01 * inverse);
}

TEST(ForwardCorrection, BadDesiredResponseIsRefusedBeforeAnyIteration) {
  const ForwardModel model = resonant_rig(2, 2, 10);
  signal::TimeHistory desired = model.apply(smooth_drive(200, 2, kRate, 0.01, 1));
  desired(40, 1) = std::nan("");
  try {
    forward_correction(model, desired);
    FAIL() << "NaN accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("sample 40"), std::string::npos) << e.what();
  }
  desired.data().col(1).setZero();
  try {
    forward_correction(model, desired);
    FAIL() << "a zero channel accepted with default weights";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("SPINDLE2"), std::string::npos) << e.what();
  }
  EXPECT_THROW(forward_correction(model, desired.select_channels({0})), std::invalid_argument);
}
