// Noise sized to the rig: against the shipped rig configuration (+-80 mm, 1 m/s, 100 m/s^2) the
// paper's +-25 mm of velocity-flat noise asks too much; sized to 80 %, its most-used limit is used
// 80 %, measured here on the drive itself with plain differences (not limit_use), and the level a
// refusal names is one that fits.
#include "rigdrive/rig/rig_config_file.hpp"
#include "rigdrive/limits/excitation_fit.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <stdexcept>

using namespace rigdrive;

namespace {

rig::RigConfig shipped_rig() { return rig::load_rig_config(std::string(RIGDRIVE_SOURCE_DIR) + "/config/rigdrive.toml"); }

signal::ExcitationSpec campaign_default(const rig::RigConfig& rig) {
  signal::ExcitationSpec s;  // the campaign's default noise: flat velocity above 5 Hz, 0.5-50 Hz, 5 -> 25 mm
  s.shape = signal::ExcitationShape::FlatVelocity;
  s.duration_s = 60.0;
  s.channels = static_cast<Eigen::Index>(rig.actuators.size());
  s.sample_rate_hz = rig.sample_rate_hz;
  for (const auto& a : rig.actuators) s.names.push_back(a.name);
  return s;
}

// The largest share of stroke, velocity and acceleration any actuator's drive uses, from the
// samples: |x - hold| over the stroke side it heads to, |dx| fs, |d2x| fs^2.
double worst_share(const signal::TimeHistory& d, const rig::RigConfig& rig) {
  const double fs = d.sample_rate();
  double worst = 0.0;
  for (Eigen::Index c = 0; c < d.channels(); ++c) {
    const auto& a = rig.actuators[static_cast<std::size_t>(c)];
    for (Eigen::Index k = 0; k < d.samples(); ++k) {
      const double x = d(k, c) - a.hold_position_m;
      worst = std::max(worst, x >= 0 ? x / (a.stroke_max_m - a.hold_position_m) : x / (a.stroke_min_m - a.hold_position_m));
      if (k >= 1) worst = std::max(worst, std::abs(d(k, c) - d(k - 1, c)) * fs / a.max_velocity_m_s);
      if (k >= 2) {
        worst = std::max(worst, std::abs(d(k, c) - 2 * d(k - 1, c) + d(k - 2, c)) * fs * fs / a.max_acceleration_m_s2);
      }
    }
  }
  return worst;
}

}  // namespace

TEST(ExcitationFit, ThePapersLevelsDoNotFitTheShippedRigAndTheFittedOnesUseEightyPercent) {
  const rig::RigConfig rig = shipped_rig();
  const signal::ExcitationSpec paper = campaign_default(rig);
  const auto lim = limits::limits_for_drive(signal::generate_excitation(paper).channel_infos(), rig);
  EXPECT_GT(worst_share(signal::generate_excitation(paper), rig), 1.0) << "the issue's finding: 25 mm asks too much";

  const limits::FittedExcitation fit = limits::fit_excitation(paper, lim, 0.8);
  EXPECT_LT(fit.scale, 1.0);
  EXPECT_DOUBLE_EQ(fit.spec.end_level / fit.spec.start_level, paper.end_level / paper.start_level);
  EXPECT_NEAR(worst_share(signal::generate_excitation(fit.spec), rig), 0.8, 1e-9);
  EXPECT_NE(fit.describe().find("80 % of the"), std::string::npos) << fit.describe();
  EXPECT_NO_THROW(limits::require_excitation_fits(fit.spec, lim));

  // Given levels that do not fit are refused, naming a level that does.
  try {
    limits::require_excitation_fits(paper, lim, 0.8);
    FAIL() << "+-25 mm must be refused on the shipped rig";
  } catch (const std::invalid_argument& e) {
    const std::string m = e.what();
    const std::string marker = "the largest end level within 80 % of the limits is ";
    const auto at = m.find(marker);
    ASSERT_NE(at, std::string::npos) << m;
    signal::ExcitationSpec named = paper;
    named.end_level = std::strtod(m.c_str() + at + marker.size(), nullptr);
    named.start_level = named.end_level * paper.start_level / paper.end_level;
    EXPECT_LE(worst_share(signal::generate_excitation(named), rig), 0.8 * (1 + 1e-3)) << m;
    EXPECT_GE(worst_share(signal::generate_excitation(named), rig), 0.8 * (1 - 1e-3)) << m;
  }
}

TEST(ExcitationFit, ABadShareIsRefused) {
  const rig::RigConfig rig = shipped_rig();
  const signal::ExcitationSpec s = campaign_default(rig);
  const auto lim = limits::limits_for_drive(signal::generate_excitation(s).channel_infos(), rig);
  EXPECT_THROW(limits::fit_excitation(s, lim, 0.0), std::invalid_argument);
  EXPECT_THROW(limits::fit_excitation(s, lim, 1.5), std::invalid_argument);
}
