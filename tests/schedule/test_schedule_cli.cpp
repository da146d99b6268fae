// `rigdrive schedule show` as a rig engineer runs it, and the documented example file read as
// the daemon reads it.

#include "schedule_test_support.hpp"

#include "rigdrive/io/atomic_file.hpp"
#include "rigdrive/schedule/plan.hpp"
#include "rigdrive/schedule/schedule_file.hpp"

#include "run_program.hpp"

#include <gtest/gtest.h>

using namespace rigdrive;

namespace {
test::ProgramRun rigdrive_cli(const std::string& args) {
  return test::run_program(std::string(RIGDRIVE_BINARY_DIR) + "/bin/rigdrive " + args);
}
}  // namespace

TEST(ScheduleExample, TheDocumentedExampleReadsAndUnrolls) {
  const std::string path = std::string(RIGDRIVE_SOURCE_DIR) + "/config/schedule-example.toml";
  const schedule::Schedule s = schedule::parse_schedule(io::read_file_bytes(path), path, "/srv/rig");
  EXPECT_EQ(s.repeats, 200);
  EXPECT_EQ(s.record_every, 50);
  const schedule::Plan p = schedule::make_plan(s);
  ASSERT_EQ(p.blocks.size(), 4u);
  EXPECT_EQ(p.blocks[3].drive, "/srv/rig/cornering.drv");
  EXPECT_DOUBLE_EQ(p.blocks[3].level, 0.9);
  EXPECT_EQ(p.plays.size(), 200u * (3 + 1 + 2 * (1 + 2)));
}

TEST(ScheduleCli, ShowPrintsThePlanAndWithTheRigChecksIt) {
  test::ScheduleDir dir;
  dir.write_drive("a.drv", test::burst(2.0, 0.03));
  const std::string ok = dir.write("S.toml", "[schedule]\nrepeats = 100\n[[entry]]\ndrive = \"a.drv\"\nrepeats = 18\n");
  const std::string rig = dir.write("rig.toml", R"([playback]
ramp_in_s = 1.0
ramp_out_s = 1.0
[[actuator]]
name = "LEFT_Z"
stroke_min_m = -0.08
stroke_max_m = 0.08
[[actuator]]
name = "RIGHT_Z"
stroke_min_m = -0.08
stroke_max_m = 0.08
)");
  auto r = rigdrive_cli("schedule show " + ok);
  ASSERT_EQ(r.status, 0) << r.output;
  // 1800 plays of 410 samples at 204.8 Hz: 3603.5 s.
  EXPECT_NE(r.output.find("1800 plays, total 1:00:04"), std::string::npos) << r.output;
  r = rigdrive_cli("schedule show " + ok + " -c " + rig);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("within the rig's limits"), std::string::npos) << r.output;
  const std::string loud = dir.write("L.toml", "[[entry]]\ndrive = \"a.drv\"\nlevel = 3\n");
  r = rigdrive_cli("schedule show " + loud + " -c " + rig);
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find("schedule refused: entry[0] (a.drv at level 3): drive refused: channel LEFT_Z, sample "), std::string::npos)
      << r.output;
  const std::string bad = dir.write("B.toml", "[[entry]]\ndrive = \"a.drv\"\nrepeat = 3\n");
  r = rigdrive_cli("schedule show " + bad);
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.output.find("B.toml:3: key 'entry[0].repeat': unknown key"), std::string::npos) << r.output;
}
