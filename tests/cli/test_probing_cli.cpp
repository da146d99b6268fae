// What probing the CLI with bad input found, held to the program's behaviour: an output that is
// an input, or in a missing directory, is refused before any work (for `play`, before the rig
// plays); a FIFO is refused, not waited on; NaN and Inf samples are counted and located by `info`.
#include "rigdrive/io/rpc3.hpp"

#include "run_program.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sys/stat.h>

namespace {

namespace fs = std::filesystem;

rigdrive::test::ProgramRun rigdrive_cli(const std::string& args) {
  // `timeout` turns a hang (a FIFO opened blocking) into a failure instead of a stuck test.
  return rigdrive::test::run_program("timeout 20 " + std::string(RIGDRIVE_BINARY_DIR) + "/bin/rigdrive " + args);
}

// One folder per test: ctest runs the tests of this file in parallel, and each SetUp clears its folder.
fs::path work() {
  return fs::path(::testing::TempDir()) / "probing_cli" / ::testing::UnitTest::GetInstance()->current_test_info()->name();
}

std::string in_work(const std::string& name) { return (work() / name).string(); }

// 64 samples of 2 channels, FLOATING_POINT; channel 2 gets `bad` values at the given samples.
void write_drive(const std::string& path, const std::vector<std::pair<int, float>>& bad = {}) {
  rigdrive::signal::TimeHistory d(rigdrive::signal::numbered_channels(2, "m", "ACT"), 204.8, 64);
  for (Eigen::Index k = 0; k < 64; ++k) {
    d(k, 0) = 0.001 * static_cast<double>(k);
    d(k, 1) = -0.002 * static_cast<double>(k);
  }
  rigdrive::io::Rpc3WriteOptions o;
  o.floating_point = true;
  o.pts_per_frame = 64;
  o.frames_per_group = 1;
  std::vector<std::uint8_t> b = rigdrive::io::encode_rpc3(d, o);
  // Data start after the header blocks; one group: channel 1's 64 floats, then channel 2's.
  const std::size_t data = std::stoul(rigdrive::io::read_rpc3_from_memory(b).header.get("NUM_HEADER_BLOCKS").value()) * 512;
  for (const auto& [k, v] : bad) std::memcpy(b.data() + data + (64 + static_cast<std::size_t>(k)) * 4, &v, 4);
  std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
}

class ProbingCli : public ::testing::Test {
 protected:
  void SetUp() override {
    fs::remove_all(work());
    fs::create_directories(work());
  }
};

}  // namespace

TEST_F(ProbingCli, AnOutputThatIsAnInputIsRefusedAndTheInputKept) {
  const std::string drive = in_work("x.drv");
  write_drive(drive);
  const auto before = fs::file_size(drive);
  for (const std::string& args : {"sysid --drive " + drive + " --response " + drive + " --kmin 0 --kmax 2 -o " + drive,
                                 "convert " + drive + " " + drive, "play " + drive + " -o " + drive + " --socket " + in_work("none.sock")}) {
    const auto r = rigdrive_cli(args);
    EXPECT_NE(r.status, 0) << args;
    EXPECT_NE(r.output.find("is the input " + drive), std::string::npos) << args << "\n" << r.output;
    EXPECT_EQ(fs::file_size(drive), before) << args;
  }
  // The same file by another name.
  const auto r = rigdrive_cli("convert " + drive + " " + (work() / "." / "x.drv").string());
  EXPECT_NE(r.output.find("is the input"), std::string::npos) << r.output;
  std::ofstream(in_work("d.txt")) << "1 1:0.5\n2 1:1.0\n";
  const auto svr = rigdrive_cli("svr train " + in_work("d.txt") + " -o " + in_work("d.txt"));
  EXPECT_NE(svr.output.find("is the input"), std::string::npos) << svr.output;
}

TEST_F(ProbingCli, AnOutputInAMissingDirectoryIsRefusedBeforeThePlay) {
  const std::string drive = in_work("x.drv");
  write_drive(drive);
  // No daemon listens on this socket: the refusal must come before the client tries to connect.
  const auto r = rigdrive_cli("play " + drive + " -o " + in_work("missing-dir/x.rsp") + " --socket " + in_work("none.sock"));
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("missing-dir does not exist (nothing was done)"), std::string::npos) << r.output;
}

TEST_F(ProbingCli, AFifoIsRefusedNotWaitedOn) {
  const std::string fifo = in_work("pipe.drv");
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  for (const std::string& args : {"info " + fifo, "svr train " + fifo + " -o " + in_work("m.txt")}) {
    const auto r = rigdrive_cli(args);
    EXPECT_NE(r.status, 124) << args << ": timed out waiting on the FIFO";
    EXPECT_NE(r.status, 0) << args;
    EXPECT_NE(r.output.find("is a FIFO, not a regular file"), std::string::npos) << args << "\n" << r.output;
  }
}

TEST_F(ProbingCli, InfoCountsAndLocatesNanAndInf) {
  const std::string drive = in_work("nan.drv");
  write_drive(drive, {{5, std::numeric_limits<float>::quiet_NaN()}, {9, std::numeric_limits<float>::infinity()},
                      {10, std::numeric_limits<float>::quiet_NaN()}});
  const auto r = rigdrive_cli("info " + drive);
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("not finite  channel 2: 2 NaN and 1 Inf samples (statistics above are of the 61 finite ones), "
                          "the first at sample 5 (0.0244141 s)"),
            std::string::npos)
      << r.output;
  EXPECT_EQ(r.output.find("channel 1:"), std::string::npos) << r.output;
  // The statistics of channel 2 are those of its finite samples: min -0.126 (sample 63), not nan.
  EXPECT_NE(r.output.find("-0.126"), std::string::npos) << r.output;
}

TEST_F(ProbingCli, ExciteSizesTheNoiseToTheRigAndRefusesALevelThatDoesNotFit) {
  const std::string rig = std::string(RIGDRIVE_SOURCE_DIR) + "/config/rigdrive.toml";
  const std::string out = in_work("sized.drv");
  auto r = rigdrive_cli("excite -o " + out + " --rig " + rig + " --shape velocity --duration 30 --float");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("noise sized to " + rig + ": "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("80 % of the"), std::string::npos) << r.output;
  const auto d = rigdrive::io::read_rpc3(out).history;
  ASSERT_EQ(d.channels(), 2);
  EXPECT_EQ(d.info(0).name, "LEFT_Z");
  EXPECT_EQ(d.sample_rate(), 204.8);
  // The shipped rig: +-80 mm, 1 m/s, 100 m/s^2; the file's samples use at most 80 % of any
  // (float32 rounding aside), and some limit very nearly 80 %.
  double worst = 0.0;
  const double fs = d.sample_rate();
  for (Eigen::Index c = 0; c < 2; ++c) {
    for (Eigen::Index k = 2; k < d.samples(); ++k) {
      worst = std::max({worst, std::abs(d(k, c)) / 0.08, std::abs(d(k, c) - d(k - 1, c)) * fs / 1.0,
                        std::abs(d(k, c) - 2 * d(k - 1, c) + d(k - 2, c)) * fs * fs / 100.0});
    }
  }
  EXPECT_NEAR(worst, 0.8, 1e-4);

  const std::string refused = in_work("refused.drv");
  r = rigdrive_cli("excite -o " + refused + " --rig " + rig + " --shape velocity --duration 30 --end-level 0.025");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("the largest end level within 80 % of the limits is "), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(refused));
}
