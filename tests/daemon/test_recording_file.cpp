// The recorder streaming the full record to an RPC III file while the drive plays: the finished
// file holds exactly what the in-memory recorder assembles from the same ticks, a partial file
// mid-play holds everything up to the last flush, and a fault leaves a finished file that says so.

#include "engine_rig.hpp"

#include "rigdrive/io/file_error.hpp"
#include "rigdrive/io/rpc3.hpp"
#include "rigdrive/io/rpc3_stream.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <unistd.h>

using namespace rigdrive;
using daemon::PlaybackState;
using daemon::RequestKind;

namespace {

class TempDir {
 public:
  TempDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ = std::filesystem::temp_directory_path() /
            ("rigdrive-recording-" + std::string(info->name()) + "-" + std::to_string(::getpid()));
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  std::string file(const std::string& name) const { return (path_ / name).string(); }

 private:
  std::filesystem::path path_;
};

// Float32 is what the file stores: the in-memory value as the file must hold it.
double as_stored(double x) { return static_cast<double>(static_cast<float>(x)); }

// Rows [0, rows) of `file` equal `memory` as float32, channel for channel.
void expect_same_rows(const signal::TimeHistory& file, const signal::TimeHistory& memory, Eigen::Index rows) {
  ASSERT_EQ(file.channels(), memory.channels());
  ASSERT_LE(rows, memory.samples());
  ASSERT_GE(file.samples(), rows);
  for (Eigen::Index c = 0; c < memory.channels(); ++c) {
    ASSERT_EQ(file.info(c).name, memory.info(c).name);
    for (Eigen::Index t = 0; t < rows; ++t) ASSERT_EQ(file(t, c), as_stored(memory(t, c))) << memory.info(c).name << " tick " << t;
  }
}

}  // namespace

TEST(RecordingFile, StreamedRecordEqualsTheInMemoryOneAndPartialHoldsTheFlushedPart) {
  TempDir dir;
  test::EngineRig rig;
  const auto drive = test::smooth_drive(3.0);
  const daemon::LoadedDrive loaded = daemon::load_drive(drive, rig.rig);
  const std::string path = dir.file("play.rsp");
  const double flush_s = 0.25;
  const long long flush_every = std::llround(flush_s * rig.rig.sample_rate_hz);  // 51 ticks
  daemon::Recorder memory(rig.rig, loaded.samples);
  daemon::Recorder streamed(rig.rig, loaded.samples, {path, flush_s});
  ASSERT_TRUE(std::filesystem::exists(path + io::partial_suffix));
  ASSERT_TRUE(rig.engine.request({RequestKind::arm, &loaded}));
  rig.engine.tick();
  ASSERT_TRUE(rig.engine.request({RequestKind::start, nullptr}));
  bool checked_partial = false;
  for (int t = 0; t < 5000 && !memory.finished(); ++t) {
    rig.engine.tick();
    daemon::TickRecord r;
    while (rig.records.pop(r)) {
      memory.add(r);
      streamed.add(r);
    }
    if (t == 400) {
      // Mid-play: the partial file holds exactly the ticks up to the last flush, as recorded.
      const io::Rpc3File partial = io::read_rpc3(path + io::partial_suffix);
      EXPECT_EQ(partial.header.get(io::partial_key), "YES");
      const long long ticks = streamed.ticks();
      EXPECT_EQ(partial.history.samples(), ticks / flush_every * flush_every);
      EXPECT_EQ(partial.header.get("RIGDRIVE_DRIVE_COMPLETED"), "NO");
      expect_same_rows(partial.history, memory.result().full, partial.history.samples());
      checked_partial = true;
    }
  }
  ASSERT_TRUE(checked_partial);
  ASSERT_TRUE(memory.finished());
  ASSERT_TRUE(streamed.finished());
  const daemon::Recording mem = memory.result();
  const daemon::Recording rec = streamed.result();
  EXPECT_EQ(rec.file, path);
  EXPECT_EQ(rec.file_error, "");
  EXPECT_EQ(rec.full.samples(), 0) << "the full record lives in the file, not in memory";
  EXPECT_EQ(rec.full_samples, mem.full.samples());
  EXPECT_FALSE(std::filesystem::exists(path + io::partial_suffix));
  const io::Rpc3File f = io::read_rpc3(path);
  ASSERT_EQ(f.history.samples(), mem.full.samples());
  expect_same_rows(f.history, mem.full, mem.full.samples());
  EXPECT_EQ(f.header.get(io::partial_key), "NO");
  EXPECT_EQ(f.header.get("RIGDRIVE_LOST_TICKS"), "0");
  EXPECT_EQ(f.header.get("RIGDRIVE_DRIVE_COMPLETED"), "YES");
  EXPECT_EQ(f.header.get("RIGDRIVE_ENDED_IN_FAULT"), "NO");
  EXPECT_EQ(f.header.get("RIGDRIVE_FIRST_PLAY_SAMPLE"), std::to_string(mem.first_play_sample));
  // The window the client gets is the same either way.
  ASSERT_EQ(rec.window.samples(), drive.samples());
  EXPECT_TRUE(rec.window.data() == mem.window.data());
}

TEST(RecordingFile, EstopMidPlayFinishesTheFileAndSaysFault) {
  TempDir dir;
  test::EngineRig rig;
  const auto drive = test::smooth_drive(3.0);
  const daemon::LoadedDrive loaded = daemon::load_drive(drive, rig.rig);
  const std::string path = dir.file("fault.rsp");
  daemon::Recorder recorder(rig.rig, loaded.samples, {path, 0.5});
  ASSERT_TRUE(rig.engine.request({RequestKind::arm, &loaded}));
  rig.engine.tick();
  ASSERT_TRUE(rig.engine.request({RequestKind::start, nullptr}));
  rig.run_until_recorded(recorder, 5000, [&](int t) {
    if (t == 300) rig.engine.request({RequestKind::estop, nullptr});
  });
  ASSERT_TRUE(recorder.finished());
  const daemon::Recording rec = recorder.result();
  ASSERT_EQ(rec.file, path) << rec.file_error;
  const io::Rpc3File f = io::read_rpc3(path);
  EXPECT_EQ(f.header.get("RIGDRIVE_ENDED_IN_FAULT"), "YES");
  EXPECT_EQ(f.header.get("RIGDRIVE_DRIVE_COMPLETED"), "NO");
  EXPECT_EQ(f.header.get("RIGDRIVE_MISSING_SAMPLES"), std::to_string(rec.missing_drive_samples));
  EXPECT_GT(rec.missing_drive_samples, 0);
  EXPECT_EQ(f.history.samples(), rec.full_samples);
}

TEST(RecordingFile, UnwritableDirectoryIsRefusedAtCreation) {
  test::EngineRig rig;
  const daemon::RecordingFile nowhere{"/nonexistent-rigdrive-dir/x.rsp", 1.0};
  EXPECT_THROW(daemon::Recorder(rig.rig, 100, nowhere), io::FileError);
}

TEST(RecordingFile, RecorderThatNeverStartedLeavesNoFile) {
  TempDir dir;
  test::EngineRig rig;
  const std::string path = dir.file("never.rsp");
  {
    daemon::Recorder recorder(rig.rig, 100, {path, 1.0});
    EXPECT_TRUE(std::filesystem::exists(path + io::partial_suffix));
  }
  EXPECT_FALSE(std::filesystem::exists(path + io::partial_suffix));
  EXPECT_FALSE(std::filesystem::exists(path));
}
