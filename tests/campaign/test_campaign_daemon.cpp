// A campaign against the rig through rigdrived: the daemon runs in-process with its embedded
// simulated trailer (lockstep pacing, so the test is exact whatever the machine load), and the
// campaign's DaemonRig talks to it over the real control socket, as `rigdrive campaign run` does
// with [rig] kind = "daemon".
#include "campaign_test_support.hpp"

#include "rigdrive/campaign/campaign.hpp"
#include "rigdrive/campaign/daemon_rig.hpp"
#include "rigdrive/campaign/play_journal.hpp"
#include "rigdrive/campaign/road_target.hpp"
#include "rigdrive/control/iteration.hpp"
#include "rigdrive/rig/rig_config_file.hpp"
#include "rigdrive/daemon/daemon.hpp"
#include "rigdrive/rig/drive_check.hpp"
#include "rigdrive/io/rpc3.hpp"
#include "rigdrive/limits/actuator_limits.hpp"
#include "rigdrive/sim/embedded_rig.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <sstream>
#include <string>
#include <unistd.h>

using namespace rigdrive;
using namespace rigdrive::campaign::testing;
namespace fs = std::filesystem;

namespace {

daemon::DaemonOptions daemon_options(const fs::path& dir) {
  daemon::DaemonOptions o;
  o.rig = rig::load_rig_config(std::string(RIGDRIVE_SOURCE_DIR) + "/config/rigdrive.toml");
  o.rig.pacing = rig::Pacing::lockstep;
  o.rig.socket_path = (dir / "control.sock").string();
  o.rig.recording_dir = (dir / "recordings").string();
  o.open_bus = sim::embedded_trailer;
  o.use_lcm = false;
  o.lock_memory = false;
  o.socket_group_check = false;
  return o;
}

// Every strategy ran, and the drive it ends with passes the shipped configuration's check.
void expect_every_best_drive_within(const campaign::CampaignOutcome& outcome, const std::string& log) {
  const auto shipped = rig::load_rig_config(std::string(RIGDRIVE_SOURCE_DIR) + "/config/rigdrive.toml");
  for (const auto& s : outcome.strategies) {
    ASSERT_FALSE(s.result.steps.empty()) << s.key << ": " << s.result.stop_reason << "\n" << log;
    EXPECT_TRUE(s.result.refusal.empty()) << s.key << ": " << s.result.refusal << "\n" << log;
    const auto refusal = rig::check_drive(s.result.best_step().drive, shipped);
    EXPECT_FALSE(refusal.has_value()) << s.key << ": " << (refusal ? refusal->message() : "");
  }
}

}  // namespace

TEST(CampaignOnTheDaemon, PlaysEveryDriveThroughRigdrivedAndConverges) {
  const fs::path dir = fresh_dir("daemon-" + std::to_string(::getpid()));
  daemon::Daemon d(daemon_options(dir));
  d.start();

  const std::string text = "[campaign]\nname = \"on-the-rig\"\n[rig]\nkind = \"daemon\"\nsocket = \"" +
                           (dir / "control.sock").string() +
                           "\"\n[excitation]\nduration_s = 12.0\nend_level = 0.01\nf_high_hz = 25.0\n[identification]\nkmin = -20\nkmax = 60\n"
                           "[target.road]\nduration_s = 4.0\n[iteration]\nstrategies = [\"linear\"]\nmax_iterations = 1\nband_high_hz = 25.0\n"
                           "tau = 0.001\n";
  const auto [spec, rig] = prepare_campaign_in(dir, text);
  EXPECT_NE(rig->describe().find("rigdrived"), std::string::npos);
  EXPECT_EQ(rig->drive_channels(), 2);
  EXPECT_EQ(rig->sample_rate(), 204.8);
  std::ostringstream log;
  const auto outcome = campaign::run_campaign(spec, *rig, log);
  // noise, road target, first drive, one iteration: all played by the daemon over the socket.
  EXPECT_EQ(outcome.plays_played, 4) << log.str();
  ASSERT_EQ(outcome.strategies.size(), 1u);
  const auto& steps = outcome.strategies[0].result.steps;
  ASSERT_EQ(steps.size(), 2u);
  EXPECT_LT(steps[1].max_error_ratio(), steps[0].max_error_ratio()) << log.str();
  int recordings = 0;
  for (const auto& e : fs::directory_iterator(dir / "recordings")) recordings += e.path().extension() == ".rsp";
  EXPECT_EQ(recordings, 4) << "the daemon keeps its own recording of every play";
}

TEST(CampaignOnTheDaemon, StretchNewtonsShortPlaysArePlayedByRigdrivedAndJournaled) {
  // A short play is an ordinary drive (the stretch with its lead-in, ramped in from the hold
  // position): the daemon arms, checks, plays and records it as any other. Few horizons and
  // Krylov vectors keep the number of short plays small.
  const fs::path dir = fresh_dir("stretch-daemon-" + std::to_string(::getpid()));
  daemon::Daemon d(daemon_options(dir));
  d.start();
  const std::string text = "[campaign]\nname = \"stretch-on-the-rig\"\n[rig]\nkind = \"daemon\"\nsocket = \"" +
                           (dir / "control.sock").string() +
                           "\"\n[excitation]\nduration_s = 12.0\nend_level = 0.01\nf_high_hz = 25.0\n[identification]\nkmin = -20\nkmax = 60\n"
                           "[target.road]\nduration_s = 4.0\n[iteration]\nstrategies = [\"stretch-newton\"]\nmax_iterations = 1\n"
                           "band_high_hz = 25.0\ntau = 0.001\n[stretch_newton]\nkrylov = 1\nhorizon_step_s = 2.0\nhorizon_tail_s = 0.2\n"
                           "lead_in_s = 0.5\nsettle_s = 0.5\n";
  const auto [spec, rig] = prepare_campaign_in(dir, text);
  std::ostringstream log;
  const auto outcome = campaign::run_campaign(spec, *rig, log);
  ASSERT_EQ(outcome.strategies.size(), 1u) << log.str();
  const auto& steps = outcome.strategies[0].result.steps;
  ASSERT_EQ(steps.size(), 2u) << log.str();
  const int shorts = steps[1].short_plays.plays;
  EXPECT_GT(shorts, 0) << log.str();
  EXPECT_LT(steps[1].max_error_ratio(), steps[0].max_error_ratio()) << log.str();
  // noise, road target, first drive, the short plays, the full play: all by the daemon.
  EXPECT_EQ(outcome.plays_played, 4 + shorts) << log.str();
  int recordings = 0;
  for (const auto& e : fs::directory_iterator(dir / "recordings")) recordings += e.path().extension() == ".rsp";
  EXPECT_EQ(recordings, 4 + shorts) << "the daemon keeps its own recording of every play, short ones too";
  int journaled_short = 0;
  for (const auto& e : campaign::read_journal(spec.directory)) journaled_short += e.label.find(".short-") != std::string::npos;
  EXPECT_EQ(journaled_short, shorts);
  expect_every_best_drive_within(outcome, log.str());
}

TEST(CampaignOnTheDaemon, ADriveOverALimitIsRefusedByTheDaemonAndNothingPlays) {
  const fs::path dir = fresh_dir("refused-" + std::to_string(::getpid()));
  daemon::Daemon d(daemon_options(dir));
  d.start();
  campaign::DaemonRig rig((dir / "control.sock").string());
  signal::TimeHistory drive({{"LEFT_Z", "m"}, {"RIGHT_Z", "m"}}, 204.8, Eigen::MatrixXd::Zero(400, 2));
  drive(200, 0) = 5.0;  // five metres: far beyond any stroke
  try {
    rig.play(drive);
    FAIL() << "a drive over the stroke must be refused";
  } catch (const control::DriveRefused& e) {
    EXPECT_NE(std::string(e.what()).find("LEFT_Z"), std::string::npos) << e.what();
  }
}

TEST(CampaignOnTheDaemon, TheNoiseIsSizedToTheLimitsTheDaemonSays) {
  // The shipped configuration (+-80 mm, 1 m/s, 100 m/s^2) and no levels in the campaign: the
  // default noise (+-25 mm, velocity-flat) would be refused; sized to 80 % of the limits the
  // daemon reports, it plays and the campaign runs to its end.
  const fs::path dir = fresh_dir("sized-" + std::to_string(::getpid()));
  daemon::Daemon d(daemon_options(dir));
  d.start();
  campaign::DaemonRig probe((dir / "control.sock").string());
  const auto limits = probe.limits();
  ASSERT_TRUE(limits.has_value());
  EXPECT_EQ(limits->actuators.size(), 2u);
  EXPECT_EQ(limits->actuators[0].max_velocity_m_s, 1.0);

  const std::string text = "[campaign]\nname = \"sized\"\n[rig]\nkind = \"daemon\"\nsocket = \"" +
                           (dir / "control.sock").string() +
                           "\"\n[excitation]\nduration_s = 12.0\n[identification]\nkmin = -20\nkmax = 60\n"
                           "[target.road]\nduration_s = 4.0\n[iteration]\nstrategies = [\"linear\"]\nmax_iterations = 1\n"
                           "band_high_hz = 25.0\ntau = 0.001\n";
  const auto [spec, rig] = prepare_campaign_in(dir, text);
  std::ostringstream log;
  const auto outcome = campaign::run_campaign(spec, *rig, log);
  EXPECT_NE(log.str().find("noise sized to the actuators' limits: "), std::string::npos) << log.str();
  EXPECT_NE(log.str().find("80 % of the"), std::string::npos) << log.str();
  EXPECT_EQ(outcome.plays_played, 4) << log.str();
  ASSERT_EQ(outcome.strategies.size(), 1u);
}

TEST(CampaignOnTheDaemon, TheShippedConfigurationWithNoExcitationTableRunsToTheEnd) {
  // What a new user runs first: rigdrived with config/rigdrive.toml, a campaign file with no
  // [excitation] and no [limits]: the noise is sized to the limits rigdrived says, each
  // strategy's drives are solved within them, and every strategy runs. (The default 180 s of
  // noise plays at the rig's pace: this test takes over three minutes.)
  const fs::path dir = fresh_dir("shipped-" + std::to_string(::getpid()));
  daemon::Daemon d(daemon_options(dir));
  d.start();
  const std::string text = "[campaign]\nname = \"shipped\"\n[rig]\nkind = \"daemon\"\nsocket = \"" +
                           (dir / "control.sock").string() +
                           "\"\n[identification]\nkmin = -20\nkmax = 60\n[nonlinear]\npoints_per_record = 150\nmax_points = 600\n"
                           "[target.road]\nduration_s = 2.0\n[iteration]\nmax_iterations = 1\ntau = 0.001\n";
  const auto [spec, rig] = prepare_campaign_in(dir, text);
  ASSERT_EQ(spec.iteration.strategies.size(), 2u) << "the default strategies";
  std::ostringstream log;
  const auto outcome = campaign::run_campaign(spec, *rig, log);
  EXPECT_NE(log.str().find("noise sized to the actuators' limits: "), std::string::npos) << log.str();
  EXPECT_NE(log.str().find("solved within them (limits.policy = \"optimize\")"), std::string::npos) << log.str();
  EXPECT_NE(log.str().find("step 7/7 done"), std::string::npos) << log.str();
  ASSERT_EQ(outcome.strategies.size(), 2u);
  expect_every_best_drive_within(outcome, log.str());
}

TEST(CampaignOnTheDaemon, ATargetBeyondTheRigEndsWithEveryStrategysBestDriveWithinTheLimits) {
  // The rig's answer to a road, scaled until its drive would ask 2.5 times what the actuators
  // have: every strategy's drives beyond the limits are replaced by the nearest drive within
  // them, no drive is refused, and every strategy runs.
  const fs::path dir = fresh_dir("beyond-" + std::to_string(::getpid()));
  daemon::Daemon d(daemon_options(dir));
  d.start();
  campaign::DaemonRig probe((dir / "control.sock").string());
  campaign::RoadSpec road;
  road.duration_s = 4.0;
  road.sample_rate_hz = probe.sample_rate();
  const signal::TimeHistory road_drive = campaign::road_drive(road, probe.drive_channels());
  const auto shipped = probe.limits();
  ASSERT_TRUE(shipped.has_value());
  double worst = 0.0;
  for (const auto& u : limits::limit_use(road_drive, limits::limits_for_drive(road_drive.channel_infos(), *shipped))) {
    worst = std::max(worst, u.worst());
  }
  ASSERT_GT(worst, 0.0);
  signal::TimeHistory target = probe.play(road_drive);
  target.data() *= 2.5 / worst;
  io::Rpc3WriteOptions o;
  o.floating_point = true;
  io::write_rpc3((dir / "beyond.rsp").string(), target, o);

  const std::string text = "[campaign]\nname = \"beyond\"\n[rig]\nkind = \"daemon\"\nsocket = \"" +
                           (dir / "control.sock").string() +
                           "\"\n[excitation]\nduration_s = 20.0\n[identification]\nkmin = -20\nkmax = 60\n"
                           "[nonlinear]\npoints_per_record = 150\nmax_points = 600\n[target]\nfile = \"beyond.rsp\"\n"
                           "[iteration]\nstrategies = [\"linear\", \"predict-correct\", \"observe-adapt-diff\"]\n"
                           "max_iterations = 2\nband_high_hz = 25.0\ntau = 0.001\n";
  const auto [spec, rig] = prepare_campaign_in(dir, text);
  std::ostringstream log;
  const auto outcome = campaign::run_campaign(spec, *rig, log);
  EXPECT_NE(log.str().find("replaced by the nearest drive within them"), std::string::npos) << log.str();
  ASSERT_EQ(outcome.strategies.size(), 3u);
  expect_every_best_drive_within(outcome, log.str());
  for (const auto& s : outcome.strategies) EXPECT_EQ(s.result.steps.size(), 3u) << s.key << ": " << s.result.stop_reason;
}
