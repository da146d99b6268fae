// What a schedule leaves on disk as it plays: the progress file (atomic, read back whole) and the
// per-play summary (RMS, peak and drift per channel; only whole lines count as plays made).

#include "schedule_test_support.hpp"

#include "rigdrive/io/file_error.hpp"
#include "rigdrive/schedule/play_summary.hpp"
#include "rigdrive/schedule/progress_file.hpp"
#include "rigdrive/schedule/response_file.hpp"
#include "rigdrive/schedule/schedule_file.hpp"
#include "rigdrive/signal/damage.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

using namespace rigdrive;

TEST(PlayStats, RmsPeakAndDriftAgainstTheReference) {
  // Reference: channel 0 is 1, -1, 1, -1; channel 1 is 2 everywhere. The play: channel 0 is
  // 1.1 times the reference, channel 1 equal to it.
  std::vector<float> ref;
  for (int k = 0; k < 4; ++k) {
    ref.push_back(k % 2 == 0 ? 1.0f : -1.0f);
    ref.push_back(2.0f);
  }
  schedule::PlayStats s(2, [&](long long k) { return k < 4 ? ref.data() + 2 * k : nullptr; });
  for (int k = 0; k < 4; ++k) {
    const float x[2] = {1.1f * ref[static_cast<std::size_t>(2 * k)], 2.0f};
    s.add(k, x, k != 2);
  }
  EXPECT_EQ(s.samples(), 4);
  EXPECT_EQ(s.lost(), 1);
  EXPECT_NEAR(s.rms(0), 1.1, 1e-6);
  EXPECT_NEAR(s.peak(0), 1.1, 1e-6);
  EXPECT_NEAR(s.rms(1), 2.0, 1e-6);
  EXPECT_NEAR(s.drift(0), 0.1, 1e-6);
  EXPECT_EQ(s.drift(1), 0.0);
  EXPECT_NEAR(s.max_drift(), 0.1, 1e-6);
  std::vector<float> kept;
  schedule::PlayStats first(2, {}, [&](const float* row) { kept.insert(kept.end(), row, row + 2); });
  for (int k = 0; k < 4; ++k) first.add(k, ref.data() + 2 * k, true);
  EXPECT_EQ(first.drift(0), 0.0);
  EXPECT_EQ(kept, ref);
}

TEST(PlayStats, PseudoDamageAsTheDamageMeasureComputesItOnTheWholeResponse) {
  // A noisy signal with plateaus and repeated values: the turning points collected sample by
  // sample must give what signal::pseudo_damage finds on the whole record.
  const auto d = test::burst(3.0, 1.0, 3.0);
  Eigen::MatrixXd x(d.samples(), 1);
  schedule::PlayStats s(1);
  for (Eigen::Index k = 0; k < d.samples(); ++k) {
    float v = static_cast<float>(d(k, 0) + 0.2 * std::sin(1.7 * static_cast<double>(k * k % 97)));
    if (k % 13 == 0 && k > 0) v = static_cast<float>(x(k - 1, 0));  // plateaus
    x(k, 0) = v;
    s.add(k, &v, true);
  }
  const Eigen::MatrixXd expected = signal::pseudo_damage(x, signal::default_damage_exponents());
  const std::vector<double> got = s.damage(0);
  ASSERT_EQ(got.size(), 3u);
  for (std::size_t e = 0; e < 3; ++e) EXPECT_NEAR(got[e], expected(static_cast<Eigen::Index>(e), 0), 1e-9 * expected(static_cast<Eigen::Index>(e), 0)) << e;
  EXPECT_GT(got[0], 0.0);
}

TEST(PlaySummary, AppendsLinesAndCountsOnlyWholeOnes) {
  test::ScheduleDir dir;
  const std::string path = dir.file("summary.csv");
  EXPECT_TRUE(schedule::plays_in(path).empty());
  schedule::PlayStats s(1);
  const float x[1] = {0.5f};
  s.add(0, x, true);
  for (long long p : {0LL, 1LL, 2LL}) {
    schedule::append_play(path, {"SPINDLE_L_AZ"}, schedule::PlayRecord{p, 0, "entry[0]", "a,b.drv", 1.0, p, p, "T"}, s);
  }
  EXPECT_EQ(schedule::plays_in(path), (std::vector<long long>{0, 1, 2}));
  std::ifstream in(path);
  std::string header, line;
  std::getline(in, header);
  EXPECT_EQ(header,
            "play,cycle,entry,drive,level,repeat,pass,samples,lost_ticks,end_utc,SPINDLE_L_AZ_rms,SPINDLE_L_AZ_peak,"
            "SPINDLE_L_AZ_drift,SPINDLE_L_AZ_damage_b3,SPINDLE_L_AZ_damage_b5,SPINDLE_L_AZ_damage_b8");
  std::getline(in, line);
  EXPECT_EQ(line, "0,0,entry[0],\"a,b.drv\",1,0,0,1,0,T,0.5,0.5,0,0,0,0");
  std::ofstream(path, std::ios::app) << "3,0,entry[0],a.drv";  // a crash mid-append: no newline
  EXPECT_EQ(schedule::plays_in(path), (std::vector<long long>{0, 1, 2}));
}

TEST(ProgressFile, ReadsBackWhatWasWrittenAndNamesABadFile) {
  test::ScheduleDir dir;
  const std::string path = dir.file("progress");
  schedule::write_progress(path, schedule::Progress{"/rig/S.toml", 600, 17, 1234, "/rig/summary.csv", "playing"});
  const schedule::Progress p = schedule::read_progress(path);
  EXPECT_EQ(p.schedule, "/rig/S.toml");
  EXPECT_EQ(p.plays, 600);
  EXPECT_EQ(p.next_play, 17);
  EXPECT_EQ(p.sample, 1234);
  EXPECT_EQ(p.summary, "/rig/summary.csv");
  EXPECT_EQ(p.state, "playing");
  std::ofstream(path) << "schedule=/x\nplays=ten\n";
  try {
    schedule::read_progress(path);
    FAIL();
  } catch (const schedule::ScheduleError& e) {
    EXPECT_NE(std::string(e.what()).find("plays is not a count: ten"), std::string::npos) << e.what();
  }
  EXPECT_THROW(schedule::read_progress(dir.file("none")), schedule::ScheduleError);
}

// The drift reference on disk: written row by row, whole only once committed, read back a chunk
// at a time in any order; a file of part of a sample, or none, is no reference.
TEST(ResponseFile, WrittenRowByRowReadBackAcrossChunks) {
  const std::string dir = ::testing::TempDir() + "response-file";
  std::filesystem::create_directories(dir);
  const std::string path = dir + "/reference-0.f32";
  const int channels = 3;
  const long long samples = 10000;  // more than one write buffer and several read chunks
  auto value = [](long long k, int c) { return static_cast<float>(0.001 * static_cast<double>(k) - c); };
  {
    schedule::ResponseFileWriter unfinished(path, channels);
    const float row[3] = {1, 2, 3};
    unfinished.add(row);
  }
  EXPECT_FALSE(std::filesystem::exists(path)) << "a play that did not end is no reference";
  EXPECT_FALSE(std::filesystem::exists(path + ".part"));
  EXPECT_EQ(schedule::reference_samples(path, channels), -1);
  {
    schedule::ResponseFileWriter w(path, channels);
    for (long long k = 0; k < samples; ++k) {
      const float row[3] = {value(k, 0), value(k, 1), value(k, 2)};
      w.add(row);
    }
    EXPECT_FALSE(std::filesystem::exists(path));
    w.commit();
  }
  EXPECT_EQ(schedule::reference_samples(path, channels), samples);
  EXPECT_EQ(schedule::reference_samples(path, 7), -1) << "30000 floats are not whole samples of 7";
  schedule::ResponseFileReader r(path, channels, 1000);
  EXPECT_EQ(r.samples(), samples);
  for (long long k : {0LL, 1LL, 999LL, 1000LL, 5555LL, 17LL, 9999LL}) {
    const float* row = r.row(k);
    ASSERT_NE(row, nullptr) << k;
    for (int c = 0; c < channels; ++c) EXPECT_EQ(row[c], value(k, c)) << k << " " << c;
  }
  EXPECT_EQ(r.row(samples), nullptr);
  EXPECT_EQ(r.row(-1), nullptr);
  EXPECT_THROW(schedule::ResponseFileReader(dir + "/none.f32", channels), io::FileError);
  std::filesystem::remove_all(dir);
}
