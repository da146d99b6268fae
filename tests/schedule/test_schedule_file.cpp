// SCHEDULE.toml: read strictly (file, line and key in every error), drives found beside the
// schedule, loops unrolled into plays in the order the rig makes them.

#include "schedule_test_support.hpp"

#include "rigdrive/schedule/plan.hpp"
#include "rigdrive/schedule/schedule_file.hpp"

#include <gtest/gtest.h>

#include <filesystem>

using namespace rigdrive;

namespace {

std::string error_of(const std::string& toml) {
  try {
    schedule::parse_schedule(toml, "S.toml", "/rig/schedules");
  } catch (const config::ConfigFileError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(ScheduleFile, ReadsTheIssuesExampleWithPathsBesideTheFile) {
  const schedule::Schedule s = schedule::parse_schedule(R"(
[schedule]
repeats = 200
[[entry]]
drive = "belgian.drv"
repeats = 3
level = 1.0
[[entry]]
drive = "potholes.drv"
repeats = 1
level = 0.8
join_s = 0.5
)", "S.toml", "/rig/schedules");
  EXPECT_EQ(s.repeats, 200);
  ASSERT_EQ(s.entries.size(), 2u);
  EXPECT_EQ(s.entries[0].drive, "/rig/schedules/belgian.drv");
  EXPECT_EQ(s.entries[0].repeats, 3);
  EXPECT_EQ(s.entries[1].level, 0.8);
  EXPECT_EQ(s.entries[1].join_s, 0.5);
  EXPECT_EQ(s.entries[1].label, "entry[1]");
  const schedule::Plan p = schedule::make_plan(s);
  ASSERT_EQ(p.plays.size(), 800u);
  EXPECT_EQ(p.plays[0].block, 0);
  EXPECT_EQ(p.plays[2].repeat, 2);
  EXPECT_EQ(p.plays[3].block, 1);
  EXPECT_EQ(p.plays[4].block, 0);
  EXPECT_EQ(p.plays[4].cycle, 1);
  EXPECT_EQ(p.plays[4].pass, 3);
  EXPECT_EQ(p.plays[799].pass, 199);
}

TEST(ScheduleFile, NestedLoopsMultiplyLevelsAndUnrollInOrder) {
  const schedule::Schedule s = schedule::parse_schedule(R"(
[[entry]]
drive = "/abs/a.drv"
[[entry]]
repeats = 2
level = 0.5
  [[entry.entry]]
  drive = "b.drv"
  repeats = 2
  level = 0.8
  [[entry.entry]]
  drive = "sub/c.drv"
)", "S.toml", "/rig");
  const schedule::Plan p = schedule::make_plan(s);
  ASSERT_EQ(p.blocks.size(), 3u);
  EXPECT_EQ(p.blocks[0].drive, "/abs/a.drv");
  EXPECT_EQ(p.blocks[1].label, "entry[1].entry[0]");
  EXPECT_DOUBLE_EQ(p.blocks[1].level, 0.4);
  EXPECT_EQ(p.blocks[2].drive, "/rig/sub/c.drv");
  std::vector<int> order;
  for (const auto& play : p.plays) order.push_back(play.block);
  EXPECT_EQ(order, (std::vector<int>{0, 1, 1, 2, 1, 1, 2}));
}

TEST(ScheduleFile, BadInputNamesFileLineAndKey) {
  EXPECT_EQ(error_of("[[entry]]\ndrive = \"a.drv\"\nlevle = 2\n").rfind("S.toml:3: key 'entry[0].levle': unknown key", 0), 0u)
      << error_of("[[entry]]\ndrive = \"a.drv\"\nlevle = 2\n");
  EXPECT_NE(error_of("[[entry]]\ndrive = \"a.drv\"\nlevel = 0\n").find("S.toml:3: key 'entry[0].level': must be > 0"),
            std::string::npos);
  EXPECT_NE(error_of("[[entry]]\ndrive = \"a.drv\"\nrepeats = 0\n").find("key 'entry[0].repeats': must be 1.."),
            std::string::npos);
  EXPECT_NE(error_of("[[entry]]\nrepeats = 2\n").find("key 'entry[0].drive': every entry needs a drive"), std::string::npos);
  EXPECT_NE(error_of("[[entry]]\ndrive = \"a.drv\"\n[[entry.entry]]\ndrive = \"b.drv\"\n").find("not both"), std::string::npos);
  EXPECT_NE(error_of("[schedule]\nrepeats = 2\n").find("key 'entry': at least one [[entry]]"), std::string::npos);
  EXPECT_NE(error_of("[schedule]\ndrift_warning = 0.3\ndrift_stop = 0.2\n[[entry]]\ndrive = \"a.drv\"\n")
                .find("S.toml:3: key 'schedule.drift_stop'"),
            std::string::npos);
  EXPECT_NE(error_of("[[entry]]\ndrive = \"a.drv\"\njoin_s = -1\n").find("key 'entry[0].join_s': must be >= 0"),
            std::string::npos);
  EXPECT_NE(error_of("[[entry]\n").find("S.toml:1:"), std::string::npos);
  // A misspelt key is named as unknown, not as the drive it leaves missing.
  EXPECT_EQ(error_of("[[entry]]\ndrvie = \"a.drv\"\n").rfind("S.toml:2: key 'entry[0].drvie': unknown key (known: drive, entry, ", 0), 0u)
      << error_of("[[entry]]\ndrvie = \"a.drv\"\n");
  EXPECT_NE(error_of("[schedule]\nrecord_every = -1\n[[entry]]\ndrive = \"a.drv\"\n").find("S.toml:2: key 'schedule.record_every'"),
            std::string::npos);
  EXPECT_NE(error_of("[schedule]\nrecord_budget_mb = 0\n[[entry]]\ndrive = \"a.drv\"\n").find("key 'schedule.record_budget_mb': must be > 0"),
            std::string::npos);
}

TEST(ScheduleFile, TooManyPlaysAreRefused) {
  const auto s = schedule::parse_schedule("[schedule]\nrepeats = 1000000\n[[entry]]\ndrive = \"a.drv\"\nrepeats = 2\n",
                                          "S.toml", "/rig");
  try {
    schedule::make_plan(s);
    FAIL();
  } catch (const schedule::ScheduleError& e) {
    EXPECT_NE(std::string(e.what()).find("S.toml: the schedule unrolls to more than 1000000 plays"), std::string::npos) << e.what();
  }
}

TEST(ScheduleFile, MissingFileAndUnreadableDriveAreNamed) {
  test::ScheduleDir dir;
  try {
    schedule::load_schedule(dir.file("none.toml"));
    FAIL();
  } catch (const config::ConfigFileError& e) {
    EXPECT_NE(std::string(e.what()).find("none.toml"), std::string::npos);
  }
  const std::string path = dir.write("S.toml", "[[entry]]\ndrive = \"missing.drv\"\n");
  schedule::Plan p = schedule::make_plan(schedule::load_schedule(path));
  try {
    schedule::measure_blocks(p);
    FAIL();
  } catch (const schedule::ScheduleError& e) {
    EXPECT_NE(std::string(e.what()).find("entry[0]"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("missing.drv"), std::string::npos) << e.what();
  }
}

TEST(SchedulePlan, DurationCountsPlaysJoinsAndRamps) {
  test::ScheduleDir dir;
  dir.write_drive("a.drv", test::burst(2.0, 0.01));
  dir.write_drive("b.drv", test::burst(1.0, 0.01));
  const std::string path = dir.write("S.toml", R"(
[schedule]
repeats = 3
[[entry]]
drive = "a.drv"
repeats = 2
[[entry]]
drive = "b.drv"
join_s = 0.5
)");
  const schedule::Schedule s = schedule::load_schedule(path);
  schedule::Plan p = schedule::make_plan(s);
  schedule::measure_blocks(p);
  EXPECT_EQ(p.blocks[0].samples, 410);
  // Joins: a->b in each cycle (b's join_s) and b->a between cycles (a's join_s = 0): 3 * 102.4 samples.
  EXPECT_EQ(p.join_samples(2), 102);
  EXPECT_EQ(p.join_samples(3), 0);
  EXPECT_EQ(p.join_samples(1), 0);
  const double expected = (3.0 * (2 * 410 + 205 + 102)) / 204.8;
  EXPECT_NEAR(schedule::plan_seconds(p), expected, 1e-9);
  const rig::RigConfig rig = test::trailer_rig();
  EXPECT_NEAR(schedule::plan_seconds(p, &rig), expected + 0.5, 1e-9);
  const std::string shown = schedule::describe(p, s, &rig);
  EXPECT_NE(shown.find("9 plays"), std::string::npos) << shown;
  EXPECT_NE(shown.find("entry[0]  a.drv  level 1"), std::string::npos) << shown;
  EXPECT_NE(shown.find("6 plays"), std::string::npos) << shown;
}
