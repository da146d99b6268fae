// Campaign files, the play journal, and resuming a campaign stopped by a crash.
#include "campaign_test_support.hpp"

#include "rigdrive/campaign/campaign.hpp"
#include "rigdrive/campaign/offline_rig.hpp"
#include "rigdrive/campaign/play_journal.hpp"
#include "rigdrive/control/composite_file.hpp"
#include "rigdrive/control/iteration.hpp"
#include "rigdrive/rig/rig_config_file.hpp"
#include "rigdrive/io/atomic_file.hpp"
#include "rigdrive/io/rpc3.hpp"
#include "rigdrive/rig/drive_check.hpp"
#include "rigdrive/signal/filter.hpp"
#include "rigdrive/sim/trailer.hpp"
#include "rigdrive/sysid/model_file.hpp"

#include <gtest/gtest.h>

#include <csignal>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>

using namespace rigdrive;
using namespace rigdrive::campaign::testing;
namespace fs = std::filesystem;

namespace {

std::string file_text(const fs::path& p) { return io::read_file_bytes(p.string()); }

// The samples of two RPC III files are identical, bit for bit (their DATE records may differ).
::testing::AssertionResult same_samples(const fs::path& a, const fs::path& b) {
  const auto x = io::read_rpc3(a.string()).history, y = io::read_rpc3(b.string()).history;
  if (x.samples() != y.samples() || x.channels() != y.channels()) return ::testing::AssertionFailure() << "shapes differ";
  if (!(x.data().array() == y.data().array()).all()) {
    return ::testing::AssertionFailure() << "samples differ by up to " << (x.data() - y.data()).cwiseAbs().maxCoeff();
  }
  return ::testing::AssertionSuccess();
}

int journal_plays(const fs::path& dir) { return static_cast<int>(campaign::read_journal(dir).size()); }

// Runs a small campaign once in a fresh directory and returns its spec and how many plays it made.
struct PlayedOnce {
  campaign::CampaignSpec spec;
  int plays = 0;
};
PlayedOnce played_once(const fs::path& dir, const std::string& target, const std::string& strategies) {
  FinishedCampaign run = run_campaign_in(dir, small_campaign(target, strategies));
  const int plays = journal_plays(run.spec.directory);
  return {std::move(run.spec), plays};
}

}  // namespace

TEST(CampaignSpec, BadFilesSayWhichLineAndKey) {
  EXPECT_EQ(error_of("[iteration]\nmax_iteration = 3\n").rfind("c.toml:2: key 'iteration.max_iteration': unknown key", 0), 0u)
      << error_of("[iteration]\nmax_iteration = 3\n");
  EXPECT_NE(error_of("[iteration]\nstrategies = [\"linear\", \"ilc\"]\n").find("unknown strategy \"ilc\""), std::string::npos);
  EXPECT_NE(error_of("[nonlinear]\nwindow = \"-6:6\"\n").find("c.toml:2: key 'nonlinear.window': must be \"first:last:stride\""),
            std::string::npos);
  EXPECT_NE(error_of("[iteration]\ntau = -1\n").find("key 'iteration.tau': must be > 0"), std::string::npos);
  EXPECT_NE(error_of("[target]\nfile = \"a.rsp\"\n[target.road]\n").find("not both"), std::string::npos);
  EXPECT_NE(error_of("[identification]\ngamma = \"big\"\n").find("\"auto\""), std::string::npos);
  EXPECT_NE(error_of("[identification]\nfrf = false\n[iteration]\nstrategies = [\"frf-linear\"]\n").find("frf = true"),
            std::string::npos);
  EXPECT_NE(error_of("[excitation\n").find("c.toml:1:"), std::string::npos);
  EXPECT_EQ(error_of(""), "");  // every key has a default: the demo's campaign
}

TEST(CampaignSpec, PathsAreRelativeToTheFile) {
  const auto spec = campaign::parse_campaign_spec("[campaign]\nname = \"x\"\n[target]\nfile = \"t/desired.rsp\"\n", "c.toml", "/data/rig");
  EXPECT_EQ(spec.directory, fs::path("/data/rig/x"));
  EXPECT_EQ(spec.target.file, fs::path("/data/rig/t/desired.rsp"));
  EXPECT_FALSE(spec.target.road.has_value());
}

TEST(PlayJournal, ATornLastLineIsIgnoredAndABadLineNamed) {
  const fs::path dir = fresh_dir("journal");
  std::ofstream(dir / "journal.tsv") << "# header\n1\tnoise\tplays/001-noise.drv\tplays/001-noise.rsp\n2\tlinear-0\tplays/002";
  const auto entries = campaign::read_journal(dir);
  ASSERT_EQ(entries.size(), 1u);
  EXPECT_EQ(entries[0].label, "noise");
  std::ofstream(dir / "journal.tsv") << "# header\n2\tnoise\ta\tb\n";
  try {
    campaign::read_journal(dir);
    FAIL() << "a journal that skips play 1 must be refused";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("journal.tsv:2:"), std::string::npos) << e.what();
  }
}

TEST(Campaign, RunsThenAnsweredEntirelyFromItsJournal) {
  const fs::path dir = fresh_dir("rerun");
  const auto run = run_campaign_in(dir, small_campaign());
  const auto& spec = run.spec;
  const auto& first = run.outcome;
  // noise, the road target, 3 plays per strategy (first drive + 2 iterations) at most.
  EXPECT_GE(first.plays_played, 4);
  EXPECT_EQ(first.plays_replayed, 0);
  EXPECT_EQ(journal_plays(spec.directory), first.plays_played);
  for (const char* f : {"noise.drv", "noise.rsp", "hinv.mat", "desired.rsp", "drive_linear.drv", "response_linear.rsp",
                        "drive_observe-adapt-diff.drv", "iterations.csv", "report.html", "progress.log", "campaign.toml"}) {
    EXPECT_TRUE(fs::exists(spec.directory / f)) << f;
  }
  // psi_0 with Hinv, as `rigdrive train` would have written it.
  const control::CompositeModelFile composite = control::read_composite_file((spec.directory / "composite.mat").string());
  ASSERT_TRUE(composite.psi.has_value());
  EXPECT_GT(composite.psi->model.support_vectors.rows(), 0);
  const sysid::ModelFile hinv = sysid::read_model_file((spec.directory / "hinv.mat").string());
  EXPECT_EQ(composite.linear.model.taps(), hinv.model.taps());
  EXPECT_EQ(composite.linear.model.kmin(), hinv.model.kmin());
  const std::string csv = file_text(spec.directory / "iterations.csv");
  fs::copy_file(spec.directory / "drive_observe-adapt-diff.drv", dir / "first.drv");

  EXPECT_NE(campaign::prepare_campaign_directory(spec, false).find("resuming"), std::string::npos);
  std::ostringstream again;
  const auto second = campaign::run_campaign(spec, *run.rig, again);
  EXPECT_EQ(second.plays_played, 0) << again.str();
  EXPECT_EQ(second.plays_replayed, first.plays_played);
  EXPECT_EQ(file_text(spec.directory / "iterations.csv"), csv);
  EXPECT_TRUE(same_samples(spec.directory / "drive_observe-adapt-diff.drv", dir / "first.drv"));
  EXPECT_NE(again.str().find("[journal]"), std::string::npos);
}

TEST(Campaign, KilledMidwayResumesWithNothingPlayedTwiceAndTheSameResult) {
  // The reference: the same campaign, never interrupted.
  const auto reference = run_campaign_in(fresh_dir("reference"), small_campaign());
  const auto& ref_spec = reference.spec;
  const auto& ref = reference.outcome;

  const fs::path dir = fresh_dir("killed");
  const auto spec = spec_in(dir, small_campaign());
  campaign::prepare_campaign_directory(spec, false);
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    std::ostringstream sink;
    auto rig = campaign::make_rig(spec.rig);
    campaign::run_campaign(spec, *rig, sink);
    _exit(0);
  }
  // Power loss after the third play: SIGKILL, no chance to clean up.
  for (int waited = 0; journal_plays(spec.directory) < 3 && waited < 60000; waited += 2) {
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  kill(child, SIGKILL);
  int status = 0;
  waitpid(child, &status, 0);
  const int kept = journal_plays(spec.directory);
  ASSERT_GE(kept, 3);
  ASSERT_LT(kept, ref.plays_played) << "the child finished before it was killed: the test proves nothing";

  std::ostringstream log;
  auto rig = campaign::make_rig(spec.rig);
  const auto resumed = campaign::run_campaign(spec, *rig, log);
  EXPECT_EQ(resumed.plays_replayed, kept);
  EXPECT_EQ(resumed.plays_played, ref.plays_played - kept);
  EXPECT_EQ(file_text(spec.directory / "iterations.csv"), file_text(ref_spec.directory / "iterations.csv"));
  for (const char* f : {"drive_linear.drv", "drive_observe-adapt-diff.drv", "response_observe-adapt-diff.rsp"}) {
    EXPECT_TRUE(same_samples(spec.directory / f, ref_spec.directory / f)) << f;
  }
}

TEST(Campaign, AnotherCampaignFileIsRefusedUnlessRestartedAndNothingIsDeleted) {
  const fs::path dir = fresh_dir("changed");
  auto [spec, plays] = played_once(dir, "[target.road]\nduration_s = 4.0\n", R"(["linear"])");

  spec = spec_in(dir, small_campaign("[target.road]\nduration_s = 5.0\n", R"(["linear"])"));
  try {
    campaign::prepare_campaign_directory(spec, false);
    FAIL() << "a directory holding another campaign's plays must be refused";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("--restart"), std::string::npos) << e.what();
  }
  EXPECT_NE(campaign::prepare_campaign_directory(spec, true).find("superseded-"), std::string::npos);
  int superseded = 0;
  for (const auto& entry : fs::directory_iterator(spec.directory)) {
    if (entry.path().filename().string().rfind("superseded-", 0) == 0) {
      ++superseded;
      EXPECT_EQ(static_cast<int>(campaign::read_journal(entry.path()).size()), plays);
    }
  }
  EXPECT_EQ(superseded, 1);
  EXPECT_EQ(journal_plays(spec.directory), 0);
}

TEST(Campaign, AJournalThatNoLongerMatchesStopsBeforeAnyPlay) {
  const fs::path dir = fresh_dir("mismatch");
  auto [spec, plays] = played_once(dir, "[target.road]\nduration_s = 4.0\n", R"(["linear"])");
  auto rig = campaign::make_rig(spec.rig);
  std::ostringstream log;
  spec.excitation.spec.seed = 2;  // what a changed program would do: another noise drive
  try {
    campaign::run_campaign(spec, *rig, log);
    FAIL() << "a journal made with another drive must stop the campaign";
  } catch (const campaign::JournalMismatch& e) {
    EXPECT_NE(std::string(e.what()).find("play 1"), std::string::npos) << e.what();
  }
  EXPECT_EQ(journal_plays(spec.directory), plays);
}

TEST(Campaign, ATargetAtAnotherRateIsResampledOrRefused) {
  const fs::path dir = fresh_dir("target");
  // A desired response at 409.6 Hz: the rig's own response to a road, upsampled.
  campaign::OfflineRig offline(std::make_unique<sim::TrailerAxle>(sim::TrailerParams{}));
  campaign::RoadSpec road;
  road.duration_s = 4.0;
  const signal::TimeHistory target = signal::resample(campaign::road_target(offline, road), 409.6);
  io::Rpc3WriteOptions o;
  o.floating_point = true;
  o.time_type = io::Rpc3TimeType::Response;
  io::write_rpc3((dir / "desired.rsp").string(), target, o);

  const auto resampled = run_campaign_in(dir, small_campaign("[target]\nfile = \"desired.rsp\"\n", R"(["linear"])"));
  EXPECT_NE(resampled.log.find("target resampled from 409.6 Hz to the rig's 204.8 Hz"), std::string::npos) << resampled.log;
  EXPECT_EQ(io::read_rpc3((resampled.spec.directory / "desired.rsp").string()).history.samples(), 819);

  control::Rig& rig = *resampled.rig;
  std::ostringstream log;
  auto spec = spec_in(dir, small_campaign("[target]\nfile = \"desired.rsp\"\nresample = false\n", R"(["linear"])"));
  campaign::prepare_campaign_directory(spec, true);
  try {
    campaign::run_campaign(spec, rig, log);
    FAIL() << "resample = false must refuse a target at another rate";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("409.6 Hz"), std::string::npos) << e.what();
  }

  io::write_rpc3((dir / "one.rsp").string(), target.select_channels({0}), o);
  spec = spec_in(dir, small_campaign("[target]\nfile = \"one.rsp\"\n", R"(["linear"])"));
  campaign::prepare_campaign_directory(spec, true);
  try {
    campaign::run_campaign(spec, rig, log);
    FAIL() << "a target with the wrong channel count must be refused";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("1 channels, the rig records 2 responses"), std::string::npos) << e.what();
  }
}

namespace {

// The daemon's example configuration with every stroke cut to +-`stroke` m.
fs::path tight_rig_config(const fs::path& dir, double stroke) {
  std::string text = file_text(fs::path(RIGDRIVE_SOURCE_DIR) / "config/rigdrive.toml");
  for (const std::string key : {"stroke_min_m", "stroke_max_m"}) {
    for (std::size_t at = text.find(key + " ="); at != std::string::npos; at = text.find(key + " =", at + 1)) {
      const std::size_t end = text.find('\n', at);
      const std::size_t comment = text.find('#', at);
      const std::size_t stop = comment < end ? comment : end;
      text.replace(at, stop - at, key + " = " + std::to_string(key == "stroke_min_m" ? -stroke : stroke) + " ");
    }
  }
  const fs::path p = dir / "tight.toml";
  std::ofstream(p) << text;
  return p;
}

}  // namespace

TEST(CampaignLimits, RefuseStopsBeforeAnOverLimitDrivePlaysAndClipKeepsEveryPlayInside) {
  const fs::path dir = fresh_dir("limits");
  const fs::path tight = tight_rig_config(dir, 0.012);
  const std::string limits_refuse = "[limits]\npolicy = \"refuse\"\nrig_config = \"tight.toml\"\n";
  // The noise drive stays well inside 12 mm; the road target needs more.
  const std::string target = "[target.road]\nduration_s = 6.0\nroughness_m = 0.03\n";
  const std::string base = small_campaign(target, R"(["linear"])");
  // Noise levels given as +-25 mm at the end: too much for 12 mm, so the noise itself is refused
  // before any play, naming the limit and the level that would fit. (Left out, the levels are
  // sized to the limits: tests/limits/test_excitation_fit.cpp.)
  std::string explicit_levels = base + limits_refuse;
  explicit_levels.replace(explicit_levels.find("[excitation]\nduration_s = 30.0\n"), 31,
                          "[excitation]\nduration_s = 30.0\nend_level = 0.025\n");
  auto [spec, rig] = prepare_campaign_in(dir, explicit_levels);
  std::ostringstream log;
  try {
    campaign::run_campaign(spec, *rig, log);
    FAIL() << "the noise drive exceeds the 12 mm stroke and must be refused";
  } catch (const std::runtime_error& e) {
    // The binding limit is named with its actuator (at 25 mm of velocity-flat noise, the 1 m/s).
    EXPECT_NE(std::string(e.what()).find("excitation: the noise at +-0.005 rising to +-0.025 m asks"), std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("_Z ("), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("the largest end level within 80 % of the limits is"), std::string::npos)
        << e.what();
  }
  EXPECT_EQ(journal_plays(spec.directory), 0) << "nothing may play";

  // Clip: every drive that plays is inside the limits, and the campaign completes.
  std::string clip = base + "[limits]\npolicy = \"clip\"\nrig_config = \"tight.toml\"\n";
  clip.replace(clip.find("[excitation]\nduration_s = 30.0\n"), 31, "[excitation]\nduration_s = 30.0\nend_level = 0.008\nstart_level = 0.004\nf_high_hz = 25.0\n");
  spec = spec_in(dir, clip);
  campaign::prepare_campaign_directory(spec, true);
  const auto out = campaign::run_campaign(spec, *rig, log);
  EXPECT_NE(log.str().find("clipped"), std::string::npos) << "the road target should need more than 12 mm";
  const auto rig_config = rig::load_rig_config(tight.string());
  int checked = 0;
  for (const auto& e : campaign::read_journal(spec.directory)) {
    if (e.label == "target-road") continue;  // the road itself is the hidden truth, not a campaign drive
    const auto drive = io::read_rpc3((spec.directory / e.drive_file).string()).history;
    const auto refusal = rig::check_drive(drive, rig_config);
    EXPECT_FALSE(refusal.has_value()) << e.label << ": " << (refusal ? refusal->message() : "");
    ++checked;
  }
  EXPECT_GE(checked, 3);
  EXPECT_EQ(out.strategies.size(), 1u);
}

TEST(CampaignLimits, AStrategyThatCannotGoOnStopsAtItsBestDriveAndTheNextOneRuns) {
  // The rig's check (here a hook, as a real rig's daemon would) refuses the second drive it sees
  // after the noise (linear's first: linear has no drive at all) and the fourth
  // (observe-adapt-diff's iteration 1: it stops at its first drive). Both are said, recorded in
  // the report, and the campaign runs every strategy to its end.
  const fs::path dir = fresh_dir("stopped");
  auto [spec, rig] = prepare_campaign_in(dir, small_campaign("[target.road]\nduration_s = 6.0\n",
                                                             R"(["linear", "observe-adapt-diff", "frf-linear"])", 2));
  int checked = 0;
  campaign::CampaignHooks hooks;
  hooks.check_drive = [&checked](const signal::TimeHistory&) -> std::optional<std::string> {
    ++checked;
    if (checked == 2 || checked == 4) return "test refusal number " + std::to_string(checked);
    return std::nullopt;
  };
  std::ostringstream log;
  const auto out = campaign::run_campaign(spec, *rig, log, hooks);
  ASSERT_EQ(out.strategies.size(), 3u) << log.str();

  const auto& linear = out.strategies[0].result;
  EXPECT_TRUE(linear.steps.empty());
  EXPECT_NE(linear.refusal.find("iteration 0: test refusal number 2"), std::string::npos) << linear.refusal;
  EXPECT_NE(linear.stop_reason.find("no drive could play"), std::string::npos) << linear.stop_reason;
  EXPECT_FALSE(fs::exists(spec.directory / "drive_linear.drv"));

  const auto& adapt = out.strategies[1].result;
  ASSERT_EQ(adapt.steps.size(), 1u) << log.str();
  EXPECT_NE(adapt.refusal.find("iteration 1: test refusal number 4"), std::string::npos) << adapt.refusal;
  EXPECT_NE(adapt.stop_reason.find("stopped at the best drive so far (iteration 0)"), std::string::npos) << adapt.stop_reason;
  EXPECT_TRUE(fs::exists(spec.directory / "drive_observe-adapt-diff.drv"));

  const auto& frf = out.strategies[2].result;
  EXPECT_EQ(frf.steps.size(), 3u) << "the last strategy runs its course: " << log.str();
  EXPECT_TRUE(frf.refusal.empty()) << frf.refusal;

  EXPECT_NE(log.str().find("linear stopped: no drive could play"), std::string::npos) << log.str();
  EXPECT_NE(log.str().find("observe-adapt-diff stopped: stopped at the best drive"), std::string::npos) << log.str();
  EXPECT_NE(log.str().find("no drive played; no drive could play"), std::string::npos) << "the table says it: " << log.str();
  const std::string report = file_text(spec.directory / "report.html");
  EXPECT_NE(report.find("test refusal number 2"), std::string::npos);
  EXPECT_NE(report.find("test refusal number 4"), std::string::npos);
  const std::string csv = file_text(spec.directory / "iterations.csv");
  EXPECT_EQ(csv.find("\nlinear,"), std::string::npos) << csv;
  EXPECT_NE(csv.find("\nobserve-adapt-diff,0,"), std::string::npos) << csv;
  EXPECT_NE(csv.find("\nfrf-linear,2,"), std::string::npos) << csv;
}

TEST(CampaignLimits, TheDefaultPolicySolvesWithinTheLimitsAndTheDaemonNeedsNoRigConfig) {
  const auto spec = campaign::parse_campaign_spec("[campaign]\nname = \"c\"\n", "c.toml", "/tmp");
  EXPECT_EQ(spec.limits.policy, campaign::LimitPolicy::optimize);
  EXPECT_TRUE(spec.limits.rig_config.empty());
  // rigdrived says its own limits; an offline rig needs them named for a policy asked for by name.
  EXPECT_EQ(error_of("[rig]\nkind = \"daemon\"\n[limits]\npolicy = \"clip\"\n"), "");
  EXPECT_NE(error_of("[limits]\npolicy = \"optimize\"\n").find("rig_config"), std::string::npos);
  EXPECT_EQ(error_of("[limits]\npolicy = \"refuse\"\n"), "");
}
