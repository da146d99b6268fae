// A long schedule streamed as rigdrived streams it (schedule::PlanStream into the RT loop's
// hand-off, a consumer taking one row per tick and summing each play's statistics), faster than
// real time, with the process's resident memory printed at each played hour: it must stay flat
// however long the schedule, since the rows are read from the checked drives' files in chunks.
//
//   bench_schedule_stream                      8 h of a 10-minute drive and a 5-minute one
//   bench_schedule_stream hours=24 drive_s=1800 dir=/var/tmp
//
// The drives are generated (sums of sines within the trailer rig's limits, tests/support's
// sine_drive.hpp, as the schedule's memory test plays them) into `dir`.

#include "bench_args.hpp"
#include "resident_memory.hpp"
#include "sine_drive.hpp"
#include "trailer_rig.hpp"

#include "rigdrive/daemon/playback_engine.hpp"
#include "rigdrive/io/rpc3.hpp"
#include "rigdrive/rt/handoff.hpp"
#include "rigdrive/schedule/plan_stream.hpp"
#include "rigdrive/schedule/play_summary.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

using namespace rigdrive;

int main(int argc, char** argv) {
  const auto args = bench::parse_args(argc, argv, "bench_schedule_stream");
  if (!args) return 2;
  const double hours = args->num("hours", 8.0);
  const double drive_s = args->num("drive_s", 600.0);
  const std::string dir = args->text("dir", std::filesystem::temp_directory_path().string()) + "/rigdrive-bench-schedule";
  const double fs = 204.8;
  std::filesystem::create_directories(dir);
  io::Rpc3WriteOptions w;
  w.floating_point = true;
  io::write_rpc3(dir + "/long.drv", test::sine_drive(drive_s, fs, 0.0), w);
  io::write_rpc3(dir + "/short.drv", test::sine_drive(drive_s / 2, fs, 1.0), w);
  const long long cycles = std::max(1LL, std::llround(hours * 3600.0 / (1.5 * drive_s)));
  std::ofstream(dir + "/SCHEDULE.toml") << "[schedule]\nrepeats = " << cycles
                                        << "\n[[entry]]\ndrive = \"long.drv\"\n[[entry]]\ndrive = \"short.drv\"\nlevel = 0.8\njoin_s = 0.5\n";
  schedule::Plan plan = schedule::make_plan(schedule::load_schedule(dir + "/SCHEDULE.toml"));
  schedule::measure_blocks(plan);
  const rig::RigConfig rig = test::trailer_rig();
  std::printf("%zu plays, %.2f h of drive; resident memory before streaming: %ld KiB\n", plan.plays.size(),
              schedule::plan_seconds(plan) / 3600.0, test::resident_kib());
  schedule::write_plan_rows(plan, rig, dir);
  std::printf("resident memory after writing the drives' rows: %ld KiB\n", test::resident_kib());
  schedule::PlanStream stream(plan, rig, 0, dir);
  rt::Handoff<daemon::StreamRow> ring(1024);
  daemon::StreamRow row;
  std::size_t play = 0;
  schedule::PlayStats stats(1, nullptr);
  long long rows = 0;
  const auto rows_per_hour = static_cast<long long>(std::llround(3600.0 * fs));
  const auto t0 = std::chrono::steady_clock::now();
  bool more = true;
  while (more) {
    // The feeder fills the ring; the "RT loop" empties it, one row per tick.
    while (ring.size_approx() + 1 < 1024 && (more = stream.next(row.setpoints_m))) {
      row.last = stream.last();
      ring.push(row);
      if (stream.play() != play) {
        play = stream.play();
        stats = schedule::PlayStats(1, nullptr);
      }
    }
    daemon::StreamRow taken;
    while (ring.pop(taken)) {
      const float response = static_cast<float>(taken.setpoints_m[0]);
      stats.add(rows, &response, true);
      if (++rows % rows_per_hour == 0) {
        std::printf("after %lld h played: resident memory %ld KiB\n", rows / rows_per_hour, test::resident_kib());
      }
    }
  }
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("%lld rows (%.2f h at %.1f Hz) in %.1f s; resident memory at the end: %ld KiB\n", rows,
              static_cast<double>(rows) / fs / 3600.0, fs, s, test::resident_kib());
  std::error_code ec;
  std::filesystem::remove_all(dir, ec);
  return 0;
}
