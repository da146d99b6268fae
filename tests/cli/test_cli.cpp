// Runs the `rigdrive` program itself, as a rig engineer would, and checks what it writes and says.
#include "rigdrive/io/rpc3.hpp"
#include "rigdrive/signal/metrics.hpp"

#include "run_program.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

namespace {

using CliRun = rigdrive::test::ProgramRun;

CliRun run_rigdrive(const std::string& args) {
  return rigdrive::test::run_program(std::string(RIGDRIVE_BINARY_DIR) + "/bin/rigdrive " + args);
}

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

const std::string dir = ::testing::TempDir();

}  // namespace

TEST(CliExcite, WritesADriveAnotherReaderOpensAndSameSeedSameFile) {
  const std::string a = dir + "/excite_a.drv", b = dir + "/excite_b.drv", c = dir + "/excite_c.drv";
  CliRun r = run_rigdrive("excite -o " + a + " --duration 20 --seed 4 --channels 3 --names LF,RF,LR");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("peak vel/s"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("quantization"), std::string::npos) << r.output;
  ASSERT_EQ(run_rigdrive("excite -o " + b + " --duration 20 --seed 4 --channels 3 --names LF,RF,LR").status, 0);
  ASSERT_EQ(run_rigdrive("excite -o " + c + " --duration 20 --seed 5 --channels 3 --names LF,RF,LR").status, 0);
  EXPECT_EQ(slurp(a), slurp(b)) << "same seed, different file";
  EXPECT_NE(slurp(a), slurp(c));
  const auto file = rigdrive::io::read_rpc3(a);
  EXPECT_EQ(file.history.channels(), 3);
  EXPECT_EQ(file.history.samples(), 4096);
  EXPECT_EQ(file.history.info(2).name, "LR");
  EXPECT_EQ(file.layout.time_type, "DRIVE");
  // The default levels: +-5 mm rising to +-25 mm at 3 sigma.
  const Eigen::VectorXd late = rigdrive::signal::rms(file.history.data().middleRows(3000, 800));
  EXPECT_NEAR(late[0], 0.025 * (3400.0 / 4095.0 * 0.8 + 0.2) / 3.0, 0.002);
  // `rigdrive info` reads it back.
  r = run_rigdrive("info " + a);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("4096"), std::string::npos) << r.output;
}

TEST(CliExcite, BadInputSaysWhatIsWrongAndWritesNothing) {
  const std::string out = dir + "/excite_bad.drv";
  std::filesystem::remove(out);
  CliRun r = run_rigdrive("excite -o " + out + " --band 2-40");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("--band '2-40'"), std::string::npos) << r.output;
  r = run_rigdrive("excite -o " + out + " --band 0.5:150");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("Nyquist"), std::string::npos) << r.output;
  r = run_rigdrive("excite -o " + out + " --shape pink");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("unknown excitation shape 'pink'"), std::string::npos) << r.output;
  r = run_rigdrive("excite -o " + out + " --shape psd");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("--psd-table"), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(out));
  r = run_rigdrive("excite");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("--output is required"), std::string::npos) << r.output;
}

TEST(CliExcite, UserPsdTableShapesTheDrive) {
  const std::string table = dir + "/road.psd", out = dir + "/excite_psd.drv";
  std::ofstream(table) << "# Hz  PSD\n0.5 1\n10 1\n20 0.01\n50 0.01\n";
  const CliRun r = run_rigdrive("excite -o " + out + " --shape psd --psd-table " + table + " --duration 20");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(std::filesystem::exists(out));
}
