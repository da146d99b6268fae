// Eight hours of a schedule streamed as rigdrived streams it (the checked rows read back a chunk
// at a time, each play's statistics, the entries' drift references written and read on disk):
// the resident memory stays flat. The references alone would take 12 MB if they were held
// (16 response channels of a 10- and a 5-minute drive); the rows of the drives another 3.5 MB.

#include "resident_memory.hpp"
#include "sine_drive.hpp"
#include "trailer_rig.hpp"

#include "rigdrive/io/rpc3.hpp"
#include "rigdrive/schedule/plan.hpp"
#include "rigdrive/schedule/plan_stream.hpp"
#include "rigdrive/schedule/play_summary.hpp"
#include "rigdrive/schedule/response_file.hpp"
#include "rigdrive/schedule/schedule_file.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <set>
#include <string>

using namespace rigdrive;

TEST(ScheduleMemory, EightHoursStreamWithTheResidentMemoryFlat) {
#if defined(__SANITIZE_ADDRESS__)
  // AddressSanitizer keeps freed blocks in quarantine: RSS grows by design there.
  GTEST_SKIP() << "not under AddressSanitizer (RSS is the sanitizer's); the plain build runs it";
#endif
  const double fs = 204.8;
  const int responses = 16;
  const std::string dir = ::testing::TempDir() + "schedule-memory";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  io::Rpc3WriteOptions w;
  w.floating_point = true;
  io::write_rpc3(dir + "/long.drv", test::sine_drive(600.0, fs, 0.0), w);
  io::write_rpc3(dir + "/short.drv", test::sine_drive(300.0, fs, 1.0), w);
  std::ofstream(dir + "/SCHEDULE.toml") << "[schedule]\nrepeats = 32\n[[entry]]\ndrive = \"long.drv\"\n"
                                           "[[entry]]\ndrive = \"short.drv\"\nlevel = 0.8\njoin_s = 0.5\n";
  schedule::Plan plan = schedule::make_plan(schedule::load_schedule(dir + "/SCHEDULE.toml"));
  schedule::measure_blocks(plan);
  ASSERT_GE(schedule::plan_seconds(plan), 8 * 3600.0);
  rig::RigConfig rig = test::trailer_rig();
  rig.responses.clear();
  for (int c = 0; c < responses; ++c) rig.responses.push_back({"R" + std::to_string(c + 1), "m", static_cast<std::uint8_t>(c + 1)});
  rig::validate(rig);
  schedule::write_plan_rows(plan, rig, dir);

  schedule::PlanStream stream(plan, rig, 0, dir);
  std::set<int> referenced;
  std::unique_ptr<schedule::ResponseFileReader> reader;
  std::unique_ptr<schedule::ResponseFileWriter> writer;
  std::unique_ptr<schedule::PlayStats> stats;
  int writer_block = -1;
  std::size_t play = plan.plays.size();
  double row[2] = {};
  float response[responses] = {};
  long long rows = 0;
  const auto rows_per_hour = static_cast<long long>(std::llround(3600.0 * fs));
  long rss_at_1h = -1, rss_at_8h = -1, max_drift_seen = 0;
  const long rss_before = test::resident_kib();
  while (stream.next(row)) {
    if (stream.play() != play) {
      if (writer) {
        writer->commit();
        referenced.insert(writer_block);
        writer.reset();
      }
      play = stream.play();
      const int block = plan.plays[play].block;
      const std::string path = dir + "/reference-" + std::to_string(block) + ".f32";
      reader.reset();
      schedule::PlayStats::Reference ref;
      schedule::PlayStats::Keep keep;
      if (referenced.count(block)) {
        reader = std::make_unique<schedule::ResponseFileReader>(path, responses);
        ref = [r = reader.get()](long long k) { return r->row(k); };
      } else {
        writer = std::make_unique<schedule::ResponseFileWriter>(path, responses);
        writer_block = block;
        keep = [wr = writer.get()](const float* x) { wr->add(x); };
      }
      if (stats) max_drift_seen = std::max(max_drift_seen, static_cast<long>(1e6 * stats->max_drift()));
      stats = std::make_unique<schedule::PlayStats>(responses, std::move(ref), std::move(keep));
    }
    if (stream.sample() >= 0) {
      for (int c = 0; c < responses; ++c) response[c] = static_cast<float>(row[c % 2] * (1.0 + 0.01 * c));
      stats->add(stream.sample(), response, true);
    }
    if (++rows % rows_per_hour == 0) {
      if (rows / rows_per_hour == 1) rss_at_1h = test::resident_kib();
      if (rows / rows_per_hour == 8) rss_at_8h = test::resident_kib();
    }
  }
  ASSERT_GT(rss_at_8h, 0);
  EXPECT_EQ(referenced.size(), 2u);
  // Every later play repeats its entry's first exactly: drift 0, read from the files.
  EXPECT_EQ(max_drift_seen, 0);
  EXPECT_LT(rss_at_8h - rss_before, 4096) << "KiB: before " << rss_before << ", at 1 h " << rss_at_1h << ", at 8 h " << rss_at_8h;
  EXPECT_LT(rss_at_8h - rss_at_1h, 1024) << "KiB: at 1 h " << rss_at_1h << ", at 8 h " << rss_at_8h;
  std::error_code ec;
  std::filesystem::remove_all(dir, ec);
}
