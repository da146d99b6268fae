// The short play of a stretch (control/short_play.hpp) on the offline nonlinear trailer: with a
// lead-in the plant reaches the full play's state before the stretch, so the stretch's response is
// nearly the full play's; without one the plant starts the stretch from rest and it is not. The
// drive the rig is given, checked against a rig that answers with its drive, and the windows refused.

#include "rigdrive/campaign/offline_rig.hpp"
#include "rigdrive/campaign/road_target.hpp"
#include "rigdrive/control/short_play.hpp"
#include "rigdrive/signal/metrics.hpp"
#include "rigdrive/sim/trailer.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <stdexcept>
#include <string>

using namespace rigdrive;
using control::StretchWindow;

namespace {

// The bench's rough road (docs/composite.md): bumps that lift the trailer's tires.
signal::TimeHistory rough_road(double seconds) {
  campaign::RoadSpec road;
  road.duration_s = seconds;
  road.roughness_level = 0.06;
  road.bump_height = 0.10;
  road.bumps = 8;
  return campaign::road_drive(road, 2);
}

// A rig whose response is its drive: what short_play gives it, and which rows it keeps, are then
// readable off the response. Counts its plays.
class EchoRig final : public control::Rig {
 public:
  signal::TimeHistory play(const signal::TimeHistory& drive) override {
    ++plays;
    last = drive;
    return drive;
  }
  Eigen::Index drive_channels() const override { return 2; }
  Eigen::Index response_channels() const override { return 2; }
  double sample_rate() const override { return 204.8; }
  std::string describe() const override { return "echo"; }
  int plays = 0;
  signal::TimeHistory last;
};

// What validate() says of a window on a record of `samples` samples ("" when it takes it).
std::string refusal(const StretchWindow& w, Eigen::Index samples) {
  try {
    control::validate(w, samples);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(ShortPlay, WithALeadInTheStretchIsTheFullPlaysResponse) {
  campaign::OfflineRig rig(std::make_unique<sim::TrailerAxle>(sim::TrailerParams{}));
  const signal::TimeHistory drive = rough_road(12.0);
  const double fs = drive.sample_rate();
  const auto at = [fs](double s) { return static_cast<Eigen::Index>(std::lround(s * fs)); };
  const signal::TimeHistory full = rig.play(drive);
  ASSERT_GT(rig.liftoff_substeps_last_play(), 0) << "the road should lift a tire: the plant is nonlinear there";
  const StretchWindow led{.first = at(7.0), .last = at(9.0), .lead_in = at(2.0), .ramp = at(0.25)};
  const Eigen::MatrixXd on_stretch = full.data().middleRows(led.first, led.last - led.first);

  const control::ShortPlay with = control::short_play(rig, drive, led);
  EXPECT_GT(rig.liftoff_substeps_last_play(), 0) << "a tire should lift in the lead-in or the stretch";
  StretchWindow cold = led;
  cold.lead_in = 0;
  const control::ShortPlay without = control::short_play(rig, drive, cold);

  EXPECT_EQ(with.response.samples(), led.lead_in + led.last - led.first);
  EXPECT_EQ(with.stretch().rows(), led.last - led.first);
  EXPECT_DOUBLE_EQ(with.seconds, static_cast<double>(led.played()) / fs);
  EXPECT_DOUBLE_EQ(without.seconds, static_cast<double>(cold.played()) / fs);
  const double m_with = signal::rms_error_ratio(on_stretch, with.stretch()).maxCoeff();
  const double m_without = signal::rms_error_ratio(on_stretch, without.stretch()).maxCoeff();
  std::printf("stretch 7-9 s against the full play: max m_i %.2e with 2 s of lead-in, %.2e with none\n", m_with, m_without);
  EXPECT_LT(m_with, 2e-3);
  EXPECT_GT(m_without, 0.05);
}

TEST(ShortPlay, TheRigIsGivenTheRampTheLeadInAndTheStretch) {
  const signal::TimeHistory drive = rough_road(6.0);
  const StretchWindow w{.first = 400, .last = 600, .lead_in = 150, .ramp = 40};
  EchoRig rig;
  const control::ShortPlay p = control::short_play(rig, drive, w);
  ASSERT_EQ(rig.plays, 1);
  const Eigen::MatrixXd& given = rig.last.data();
  ASSERT_EQ(given.rows(), w.played());
  EXPECT_EQ(rig.last.sample_rate(), drive.sample_rate());
  EXPECT_EQ(rig.last.info(1).name, drive.info(1).name);
  // The ramp: from the hold position 0, the same raised-cosine share s_k of the lead-in's first
  // sample on every channel, rising to it.
  const Eigen::RowVectorXd start = drive.data().row(w.lead_in_first());
  ASSERT_GT(start.cwiseAbs().minCoeff(), 1e-6) << "the lead-in should start away from the hold position";
  EXPECT_TRUE(given.row(0).isZero(0.0));
  for (Eigen::Index k = 0; k < w.ramp; ++k) {
    const double s = 0.5 * (1.0 - std::cos(std::numbers::pi * static_cast<double>(k) / static_cast<double>(w.ramp)));
    EXPECT_NEAR((given.row(k) - s * start).cwiseAbs().maxCoeff(), 0.0, 1e-12 * start.cwiseAbs().maxCoeff()) << "ramp sample " << k;
  }
  EXPECT_LT((given.row(w.ramp - 1) - start).norm(), 0.01 * start.norm());
  // Then the drive itself, from the lead-in's first sample to the stretch's end.
  EXPECT_TRUE(given.bottomRows(w.lead_in + w.last - w.first).isApprox(drive.data().middleRows(w.lead_in_first(), w.lead_in + w.last - w.first), 0.0));
  // The response kept: after the ramp, the lead-in's rows first, then the stretch.
  EXPECT_TRUE(p.response.data().isApprox(drive.data().middleRows(w.lead_in_first(), w.lead_in + w.last - w.first), 0.0));
  EXPECT_TRUE(p.stretch().isApprox(drive.data().middleRows(w.first, w.last - w.first), 0.0));
}

TEST(ShortPlay, BadWindowsAreRefusedNamingWhatAndNotPlayed) {
  using ::testing::HasSubstr;
  const Eigen::Index n = 1000;
  EXPECT_EQ(refusal({.first = 400, .last = 600, .lead_in = 400, .ramp = 50}, n), "");
  EXPECT_THAT(refusal({.first = 600, .last = 600, .lead_in = 100, .ramp = 50}, n), HasSubstr("empty stretch [600, 600)"));
  EXPECT_THAT(refusal({.first = 600, .last = 500, .lead_in = 100, .ramp = 50}, n), HasSubstr("empty stretch"));
  EXPECT_THAT(refusal({.first = 900, .last = 1001, .lead_in = 100, .ramp = 50}, n), HasSubstr("outside the record of 1000 samples"));
  EXPECT_THAT(refusal({.first = -5, .last = 100, .lead_in = 0, .ramp = 50}, n), HasSubstr("outside the record"));
  EXPECT_THAT(refusal({.first = 400, .last = 600, .lead_in = 401, .ramp = 50}, n),
              HasSubstr("lead-in of 401 samples longer than the 400 samples of room before the stretch"));
  EXPECT_THAT(refusal({.first = 400, .last = 600, .lead_in = -1, .ramp = 50}, n), HasSubstr("negative lead-in"));
  EXPECT_THAT(refusal({.first = 400, .last = 600, .lead_in = 100, .ramp = -1}, n), HasSubstr("negative ramp"));

  const signal::TimeHistory drive = rough_road(6.0);
  EchoRig rig;
  EXPECT_THROW(control::short_play(rig, drive, {.first = 100, .last = drive.samples() + 1, .lead_in = 0, .ramp = 10}), std::invalid_argument);
  EXPECT_THROW(control::short_play_drive(drive, {.first = 100, .last = 200, .lead_in = 101, .ramp = 10}), std::invalid_argument);
  EXPECT_EQ(rig.plays, 0);
}
