// Strategy "stretch-newton" named in a campaign file: its short plays go through the campaign's
// journaled rig, each labelled after the full play it is made for, counted on the progress line
// and in iterations.csv; a campaign stopped inside a pass resumes there with nothing played
// twice and the same result; its [stretch_newton] table is read strictly.

#include "campaign_test_support.hpp"

#include "rigdrive/campaign/play_journal.hpp"
#include "rigdrive/io/atomic_file.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

using namespace rigdrive;
using namespace rigdrive::campaign::testing;
namespace fs = std::filesystem;

namespace {

// tau 0.001: the trigger (5 tau) fires on the first play; few Krylov vectors keep it short.
std::string stretch_campaign() {
  return small_campaign("[target.road]\nduration_s = 6.0\n", R"(["stretch-newton"])", 2) + "[stretch_newton]\nkrylov = 4\n";
}

std::string file_text(const fs::path& p) { return io::read_file_bytes(p.string()); }

// The journal's header and its first `keep` plays, the rest cut away: a campaign stopped there.
void keep_first_plays(const fs::path& dir, int keep) {
  std::ifstream in(dir / "journal.tsv");
  std::string line, kept;
  for (int n = -1; n < keep && std::getline(in, line); ++n) kept += line + "\n";
  in.close();
  std::ofstream(dir / "journal.tsv", std::ios::trunc) << kept;
}

}  // namespace

TEST(CampaignStretchNewton, ShortPlaysAreJournaledCountedAndResumedInsideAPass) {
  const FinishedCampaign c = run_campaign_in(fresh_dir("stretch-newton"), stretch_campaign());
  ASSERT_EQ(c.outcome.strategies.size(), 1u) << c.log;
  const control::IterationResult& r = c.outcome.strategies[0].result;
  EXPECT_EQ(r.strategy, "stretch-newton");
  ASSERT_GE(r.steps.size(), 2u) << c.log;
  EXPECT_LT(r.best_step().max_error_ratio(), r.steps[0].max_error_ratio()) << c.log;
  EXPECT_NE(c.log.find("stretch-newton: pass 1: the worst stretch"), std::string::npos) << c.log;
  const int made = r.steps[1].short_plays.plays;
  ASSERT_GT(made, 0) << c.log;
  EXPECT_NE(c.log.find(", " + std::to_string(made) + " short plays, "), std::string::npos) << c.log;

  // In the journal: after stretch-newton-0, the first pass's short plays, then the full play they led to.
  const std::vector<campaign::JournalEntry> journal = campaign::read_journal(c.spec.directory);
  std::vector<std::string> labels;
  for (const auto& e : journal) labels.push_back(e.label);
  const auto first_full = std::find(labels.begin(), labels.end(), "stretch-newton-0");
  ASSERT_NE(first_full, labels.end());
  const auto at = static_cast<std::size_t>(first_full - labels.begin());
  ASSERT_GT(labels.size(), at + static_cast<std::size_t>(made) + 1);
  for (int k = 1; k <= made; ++k) EXPECT_EQ(labels[at + static_cast<std::size_t>(k)], "stretch-newton-1.short-" + std::to_string(k));
  EXPECT_EQ(labels[at + static_cast<std::size_t>(made) + 1], "stretch-newton-1");
  EXPECT_EQ(c.outcome.plays_played, static_cast<int>(journal.size()));

  // iterations.csv: the short plays of each full play, by name.
  std::ifstream csv(c.spec.directory / "iterations.csv");
  std::string header, row1;
  std::getline(csv, header);
  ASSERT_EQ(header.rfind("strategy,iteration,accepted,step,short_plays,short_play_s,m_", 0), 0u) << header;
  std::getline(csv, row1);  // iteration 0
  EXPECT_EQ(row1.rfind("stretch-newton,0,1,1,0,0,", 0), 0u) << row1;
  std::getline(csv, row1);
  EXPECT_EQ(row1.rfind("stretch-newton,1,", 0), 0u) << row1;
  std::vector<std::string> fields;
  for (std::stringstream ss(row1); std::getline(ss, row1, ',');) fields.push_back(row1);
  ASSERT_GT(fields.size(), 5u);
  EXPECT_EQ(fields[4], std::to_string(made));
  EXPECT_GT(std::stod(fields[5]), 0.0);

  // Stopped in the middle of the first pass: the journal keeps what was played, and the resumed
  // campaign answers it from there, plays the rest, and ends where the uninterrupted one did.
  const fs::path dir = fresh_dir("stretch-newton-stopped");
  const FinishedCampaign whole = run_campaign_in(dir, stretch_campaign());
  const int kept = static_cast<int>(at) + 1 + made / 2;
  keep_first_plays(whole.spec.directory, kept);
  ASSERT_EQ(static_cast<int>(campaign::read_journal(whole.spec.directory).size()), kept);
  fs::remove(whole.spec.directory / "iterations.csv");
  std::ostringstream log;
  auto rig = campaign::make_rig(whole.spec.rig);
  const campaign::CampaignOutcome resumed = campaign::run_campaign(whole.spec, *rig, log);
  EXPECT_EQ(resumed.plays_replayed, kept) << log.str();
  EXPECT_EQ(resumed.plays_played, c.outcome.plays_played - kept);
  EXPECT_EQ(file_text(whole.spec.directory / "iterations.csv"), file_text(c.spec.directory / "iterations.csv"));
}

TEST(CampaignSpecStretchNewton, EveryKeyIsReadAndDefaultsAreTheStrategysOwn) {
  const control::StretchNewtonOptions own;
  const auto plain = campaign::parse_campaign_spec("[iteration]\ntau = 0.02\n", "c.toml", "/tmp");
  EXPECT_EQ(plain.stretch_newton.tau, 0.02) << "its tau is [iteration]'s";
  EXPECT_EQ(plain.stretch_newton.above_tau, own.above_tau);
  EXPECT_EQ(plain.stretch_newton.krylov, own.krylov);
  EXPECT_EQ(plain.stretch_newton.mild_linear, own.mild_linear);
  EXPECT_EQ(plain.stretch_newton.probe_step, own.probe_step);
  EXPECT_EQ(plain.stretch_newton.lead_in_s, own.lead_in_s);

  const auto spec = campaign::parse_campaign_spec(
      "[stretch_newton]\nabove_tau = 3\nbetween = 4\nmild_linear = false\nkrylov = 12\nprobe_step = 0.05\nlead_in_s = 2\nback_s = 0.3\n"
      "ramp_s = 0.5\nsettle_s = 1\nhorizon_step_s = 0.1\nhorizon_lead_s = 0\nhorizon_tail_s = 2\nsmooth_s = 0.5\n"
      "share = 0.2\ntaper_s = 0.1\nstretches = 6\nfirst_stretches = 2\ngap_s = 1.5\nmin_stretch_share = 0.05\n",
      "c.toml", "/tmp");
  const control::StretchNewtonOptions& o = spec.stretch_newton;
  EXPECT_EQ(o.above_tau, 3.0);
  EXPECT_EQ(o.between, 4);
  EXPECT_FALSE(o.mild_linear);
  EXPECT_EQ(o.krylov, 12);
  EXPECT_EQ(o.probe_step, 0.05);
  EXPECT_EQ(o.lead_in_s, 2.0);
  EXPECT_EQ(o.back_s, 0.3);
  EXPECT_EQ(o.ramp_s, 0.5);
  EXPECT_EQ(o.settle_s, 1.0);
  EXPECT_EQ(o.horizon_step_s, 0.1);
  EXPECT_EQ(o.horizon_lead_s, 0.0);
  EXPECT_EQ(o.horizon_tail_s, 2.0);
  EXPECT_EQ(o.smooth_s, 0.5);
  EXPECT_EQ(o.share, 0.2);
  EXPECT_EQ(o.taper_s, 0.1);
  EXPECT_EQ(o.stretches, 6);
  EXPECT_EQ(o.first_stretches, 2);
  EXPECT_EQ(o.gap_s, 1.5);
  EXPECT_EQ(o.min_stretch_share, 0.05);
}

TEST(CampaignSpecStretchNewton, EachBadValueIsRefusedNamingFileLineAndKey) {
  const std::string t = "[stretch_newton]\n";
  expect_refused(t + "krylv = 3\n", "2: key 'stretch_newton.krylv'", "unknown key");
  expect_refused(t + "krylov = 0\n", "2: key 'stretch_newton.krylov'");
  expect_refused(t + "between = 0\n", "2: key 'stretch_newton.between'");
  expect_refused(t + "mild_linear = 1\n", "2: key 'stretch_newton.mild_linear'");
  expect_refused(t + "probe_step = 0\n", "2: key 'stretch_newton.probe_step'", "must be > 0");
  expect_refused(t + "probe_step = 1.5\n", "2: key 'stretch_newton.probe_step'", "must be below 1");
  expect_refused(t + "share = 1\n", "2: key 'stretch_newton.share'", "must be below 1");
  expect_refused(t + "stretches = 0\n", "2: key 'stretch_newton.stretches'");
  expect_refused(t + "min_stretch_share = 1\n", "2: key 'stretch_newton.min_stretch_share'", "must be below 1");
  expect_refused(t + "gap_s = -1\n", "2: key 'stretch_newton.gap_s'", "must be >= 0");
  expect_refused(t + "ramp_s = 0\n", "2: key 'stretch_newton.ramp_s'", "must be > 0");
  expect_refused(t + "lead_in_s = -1\n", "2: key 'stretch_newton.lead_in_s'", "must be >= 0");
  expect_refused(t + "above_tau = inf\n", "2: key 'stretch_newton.above_tau'", "must be finite");
  expect_refused(t + "horizon_step_s = \"fine\"\n", "2: key 'stretch_newton.horizon_step_s'", "must be a number");
}

TEST(CampaignSpecStretchNewton, ThePresetReads) {
  const auto spec = campaign::load_campaign_spec(fs::path(RIGDRIVE_SOURCE_DIR) / "config/campaign-stretch-newton.toml");
  EXPECT_NE(std::find(spec.iteration.strategies.begin(), spec.iteration.strategies.end(), "stretch-newton"),
            spec.iteration.strategies.end());
  EXPECT_FALSE(spec.iteration.gain.has_value()) << "measured with full steps";
  EXPECT_EQ(spec.stretch_newton.tau, 0.005);
  ASSERT_TRUE(spec.target.road.has_value());
  EXPECT_EQ(spec.target.road->bumps, 20);
}

TEST(CampaignSpecStretchNewton, TheCornersPresetReadsWithSixStretchesAPass) {
  const auto spec = campaign::load_campaign_spec(fs::path(RIGDRIVE_SOURCE_DIR) / "config/campaign-corners-stretch-newton.toml");
  EXPECT_EQ(spec.rig.plant, "corners");
  EXPECT_EQ(spec.stretch_newton.stretches, 6);
  EXPECT_EQ(spec.stretch_newton.first_stretches, 1);
  EXPECT_EQ(spec.stretch_newton.tau, 0.005);
}
