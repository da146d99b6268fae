// A schedule is checked whole before the rig moves: every entry at its level against every
// actuator limit, and every seam between plays (back to back, join taper, step).

#include "schedule_test_support.hpp"

#include "rigdrive/schedule/plan.hpp"
#include "rigdrive/schedule/schedule_check.hpp"

#include <gtest/gtest.h>

using namespace rigdrive;

namespace {

schedule::Plan plan_of(const test::ScheduleDir& dir, const std::string& toml) {
  schedule::Plan p = schedule::make_plan(schedule::load_schedule(dir.write("S.toml", toml)));
  schedule::measure_blocks(p);
  return p;
}

}  // namespace

TEST(ScheduleCheck, AScheduleWithinTheLimitsPasses) {
  test::ScheduleDir dir;
  dir.write_drive("a.drv", test::burst(2.0, 0.03));
  dir.write_drive("b.drv", test::burst(1.0, 0.02, 3.0, 0.005));
  const auto p = plan_of(dir, "[schedule]\nrepeats = 2\n[[entry]]\ndrive = \"a.drv\"\nrepeats = 2\n[[entry]]\ndrive = "
                              "\"b.drv\"\njoin_s = 0.5\n[[entry]]\ndrive = \"a.drv\"\nlevel = 2.0\njoin_s = 0.5\n");
  const auto r = schedule::check_plan(p, test::trailer_rig());
  EXPECT_FALSE(r.has_value()) << r->message();
}

TEST(ScheduleCheck, ALevelBeyondTheStrokeIsRefusedNamingEntryChannelSampleLimit) {
  test::ScheduleDir dir;
  dir.write_drive("a.drv", test::burst(2.0, 0.03));
  // At level 1 a fits; at 3 its peak (about 0.09 m) is beyond the 0.08 m stroke.
  const auto p = plan_of(dir, "[[entry]]\ndrive = \"a.drv\"\n[[entry]]\ndrive = \"a.drv\"\nlevel = 3.0\n");
  const auto r = schedule::check_plan(p, test::trailer_rig());
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(r->entry, "entry[1] (a.drv at level 3)");
  EXPECT_EQ(r->refusal.channel, "LEFT_Z");
  EXPECT_GT(r->refusal.sample, 0);
  EXPECT_EQ(r->refusal.limit.rfind("stroke_", 0), 0u);
  const std::string m = r->message();
  EXPECT_NE(m.find("entry[1]"), std::string::npos) << m;
  EXPECT_NE(m.find("channel LEFT_Z"), std::string::npos) << m;
  EXPECT_NE(m.find("sample " + std::to_string(r->refusal.sample)), std::string::npos) << m;
  // The refused sample really is beyond the limit at that level.
  const auto d = test::burst(2.0, 0.03);
  EXPECT_GT(std::fabs(3.0 * d(r->refusal.sample, 0)), 0.08);
}

TEST(ScheduleCheck, AStepBetweenDrivesIsRefusedAndAJoinTaperMakesItPass) {
  test::ScheduleDir dir;
  dir.write_drive("a.drv", test::burst(1.0, 0.01));
  // b sits 2 cm off hold: a step from a's last sample (0) to 0.02 m in one tick is 4 m/s.
  dir.write_drive("b.drv", test::burst(1.0, 0.01, 2.0, 0.02));
  const auto stepped = plan_of(dir, "[[entry]]\ndrive = \"a.drv\"\n[[entry]]\ndrive = \"b.drv\"\n");
  const auto r = schedule::check_plan(stepped, test::trailer_rig());
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(r->refusal.limit, "max_velocity_m_s");
  EXPECT_NE(r->seam.find("step (join_s = 0) from entry[0] into entry[1]"), std::string::npos) << r->message();
  EXPECT_NE(r->seam.find("the start of entry[1]"), std::string::npos) << r->message();
  EXPECT_EQ(r->refusal.sample, 0) << r->message();
  const auto joined = plan_of(dir, "[[entry]]\ndrive = \"a.drv\"\n[[entry]]\ndrive = \"b.drv\"\njoin_s = 0.5\n");
  const auto ok = schedule::check_plan(joined, test::trailer_rig());
  EXPECT_FALSE(ok.has_value()) << ok->message();
}

TEST(ScheduleCheck, BackToBackRepeatsAreCheckedAcrossTheirSeam) {
  test::ScheduleDir dir;
  // Ends 1 cm away from where it starts: once is fine (ramps), twice in a row is a step.
  signal::TimeHistory d = test::burst(1.0, 0.0);
  for (Eigen::Index k = 0; k < d.samples(); ++k) {
    d(k, 0) = 0.01 * static_cast<double>(k) / static_cast<double>(d.samples() - 1);
    d(k, 1) = 0.0;
  }
  dir.write_drive("ramp.drv", d);
  EXPECT_FALSE(schedule::check_plan(plan_of(dir, "[[entry]]\ndrive = \"ramp.drv\"\n"), test::trailer_rig()));
  const auto r = schedule::check_plan(plan_of(dir, "[[entry]]\ndrive = \"ramp.drv\"\nrepeats = 2\n"), test::trailer_rig());
  ASSERT_TRUE(r.has_value());
  EXPECT_NE(r->seam.find("back to back repeats of entry[0]"), std::string::npos) << r->message();
  EXPECT_EQ(r->refusal.channel, "LEFT_Z");
}
