// The plan as the rig plays it, row by row: repeats back to back, joins tapered from the last
// sample to the next drive's first, levels applied about hold, a resume starting at its play.

#include "schedule_test_support.hpp"

#include "rigdrive/schedule/plan_stream.hpp"

#include <gtest/gtest.h>

using namespace rigdrive;

namespace {

struct Row {
  std::size_t play;
  long long sample;
  double left, right;
};

std::vector<Row> play_out(const schedule::Plan& p, const rig::RigConfig& rig, std::size_t first, const std::string& dir) {
  schedule::write_plan_rows(p, rig, dir);
  // Chunks of 4096 rows: the drives here are shorter, the chunk boundary is tested below.
  schedule::PlanStream s(p, rig, first, dir);
  std::vector<Row> rows;
  double row[2];
  while (s.next(row)) rows.push_back({s.play(), s.sample(), row[0], row[1]});
  EXPECT_EQ(static_cast<long long>(rows.size()), s.total_rows());
  return rows;
}

}  // namespace

TEST(PlanStream, RepeatsBackToBackJoinsTaperedLevelsAboutHold) {
  test::ScheduleDir dir;
  // As the files hold them (float32).
  const auto a = io::read_rpc3(dir.write_drive("a.drv", test::burst(1.0, 0.01))).history;
  const auto b = io::read_rpc3(dir.write_drive("b.drv", test::burst(0.5, 0.01, 4.0, 0.004))).history;
  schedule::Plan p = schedule::make_plan(schedule::load_schedule(
      dir.write("S.toml", "[[entry]]\ndrive = \"a.drv\"\nrepeats = 2\n[[entry]]\ndrive = \"b.drv\"\nlevel = 0.5\njoin_s = 0.1\n")));
  schedule::measure_blocks(p);
  rig::RigConfig rig = test::trailer_rig();
  rig.actuators[0].hold_position_m = 0.002;
  const auto rows = play_out(p, rig, 0, dir.file(""));
  const long long na = a.samples(), nb = b.samples(), join = 20;  // 0.1 s at 204.8 Hz
  ASSERT_EQ(static_cast<long long>(rows.size()), 2 * na + join + nb);
  for (long long k = 0; k < na; ++k) {
    EXPECT_NEAR(rows[static_cast<std::size_t>(k)].left, a(k, 0), 1e-15);
    EXPECT_EQ(rows[static_cast<std::size_t>(na + k)].left, rows[static_cast<std::size_t>(k)].left);
    EXPECT_EQ(rows[static_cast<std::size_t>(na + k)].play, 1u);
    EXPECT_EQ(rows[static_cast<std::size_t>(na + k)].sample, k);
  }
  const double from = a(na - 1, 0);
  const double to = 0.002 + 0.5 * (b(0, 0) - 0.002);
  for (long long k = 0; k < join; ++k) {
    const Row& r = rows[static_cast<std::size_t>(2 * na + k)];
    EXPECT_EQ(r.play, 2u);
    EXPECT_EQ(r.sample, k - join);
    const double prev = k == 0 ? from : rows[static_cast<std::size_t>(2 * na + k - 1)].left;
    EXPECT_GE((r.left - prev) * (to - from), 0.0) << "the taper moves one way";
    EXPECT_GT(std::fabs(r.left - from), 0.0);
    EXPECT_LT(std::fabs(r.left - from), std::fabs(to - from));
  }
  for (long long k = 0; k < nb; ++k) {
    const Row& r = rows[static_cast<std::size_t>(2 * na + join + k)];
    EXPECT_EQ(r.sample, k);
    EXPECT_NEAR(r.left, 0.002 + 0.5 * (b(k, 0) - 0.002), 1e-15);
    EXPECT_NEAR(r.right, 0.5 * b(k, 1), 1e-15);
  }
}

TEST(PlanStream, AResumeStartsAtTheStartOfItsPlayWithoutAJoin) {
  test::ScheduleDir dir;
  // As the files hold them (float32).
  const auto a = io::read_rpc3(dir.write_drive("a.drv", test::burst(1.0, 0.01))).history;
  const auto b = io::read_rpc3(dir.write_drive("b.drv", test::burst(0.5, 0.01, 4.0, 0.004))).history;
  schedule::Plan p = schedule::make_plan(schedule::load_schedule(
      dir.write("S.toml", "[schedule]\nrepeats = 2\n[[entry]]\ndrive = \"a.drv\"\n[[entry]]\ndrive = \"b.drv\"\njoin_s = 0.1\n")));
  schedule::measure_blocks(p);
  const auto rows = play_out(p, test::trailer_rig(), 1, dir.file(""));
  // b, then a (b->a: a has no join_s, a step), then b again with its join.
  ASSERT_EQ(static_cast<long long>(rows.size()), 2 * b.samples() + a.samples() + 20);
  EXPECT_EQ(rows[0].play, 1u);
  EXPECT_EQ(rows[0].sample, 0);
  EXPECT_EQ(rows[0].left, b(0, 0));
  EXPECT_EQ(rows[static_cast<std::size_t>(b.samples())].play, 2u);
  EXPECT_EQ(rows[static_cast<std::size_t>(b.samples())].sample, 0);
  EXPECT_EQ(rows.back().play, 3u);
}

TEST(BlockRows, ReadsEveryRowAcrossChunksAndRefusesAShortFile) {
  test::ScheduleDir dir;
  const auto d = test::burst(1.0, 0.01);
  schedule::write_block_rows(dir.file("b.f64"), d, {1, 0});
  schedule::BlockRows rows(dir.file("b.f64"), 2, d.samples(), 7);
  for (Eigen::Index k = 0; k < d.samples(); ++k) {
    const double* r = rows.row(k);
    ASSERT_EQ(r[0], d(k, 1)) << k;
    ASSERT_EQ(r[1], d(k, 0)) << k;
  }
  EXPECT_EQ(rows.row(3)[1], d(3, 0));  // back again
  EXPECT_THROW(schedule::BlockRows(dir.file("b.f64"), 2, d.samples() + 1), schedule::ScheduleError);
  EXPECT_THROW(schedule::BlockRows(dir.file("none.f64"), 2, 1), schedule::ScheduleError);
}
