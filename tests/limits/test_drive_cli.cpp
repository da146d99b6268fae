// `rigdrive drive identify` and `rigdrive drive solve --forward-model` run as the real program: a
// noise run through a known plant is identified into a forward model file, the file gives the
// same drive as identifying on the spot, and every bad input stops with a message that says what
// is wrong and writes no drive (or, when only the limits fail, keeps the unconstrained drive
// beside the output, named so).

#include "limits_test_support.hpp"

#include "rigdrive/io/rpc3.hpp"
#include "rigdrive/limits/forward_model_file.hpp"
#include "rigdrive/signal/excitation.hpp"
#include "rigdrive/sysid/model_file.hpp"

#include "run_program.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

using namespace rigdrive;
using namespace rigdrive::limits::testing;
namespace fs = std::filesystem;

namespace {

const fs::path work_dir = fs::path(::testing::TempDir()) / "rigdrive_drive_cli";

std::string at(const std::string& name) { return (work_dir / name).string(); }

test::ProgramRun drive_cli(const std::string& args) {
  return test::run_program(std::string(RIGDRIVE_BINARY_DIR) + "/bin/rigdrive drive " + args);
}

void write_float(const std::string& path, const signal::TimeHistory& th, io::Rpc3TimeType type) {
  io::Rpc3WriteOptions o;
  o.floating_point = true;
  o.time_type = type;
  io::write_rpc3(path, th, o);
}

class DriveCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    fs::remove_all(work_dir);
    fs::create_directories(work_dir);
    const limits::ForwardModel plant = resonant_rig(2, 2, 20);
    signal::ExcitationSpec s;
    s.duration_s = 30.0;
    s.names = {"ACT1", "ACT2"};
    s.f_low_hz = 0.1;  // nearly white: every tap is determined without a regularizer
    s.f_high_hz = 100.0;
    const signal::TimeHistory noise = signal::generate_excitation(s);
    write_float(at("noise.drv"), noise, io::Rpc3TimeType::Drive);
    write_float(at("noise.rsp"), plant.apply(noise), io::Rpc3TimeType::Response);
    s.f_low_hz = 0.5;  // band-limited: taps 0..20 are not determined by it without a regularizer
    s.f_high_hz = 50.0;
    const signal::TimeHistory band = signal::generate_excitation(s);
    write_float(at("band.drv"), band, io::Rpc3TimeType::Drive);
    write_float(at("band.rsp"), plant.apply(band), io::Rpc3TimeType::Response);
    const signal::TimeHistory target = plant.apply(smooth_drive(1024, 2, 204.8, 0.02, 4));
    write_float(at("target.rsp"), target, io::Rpc3TimeType::Response);
    write_float(at("target3.rsp"), resonant_rig(3, 2, 20).apply(smooth_drive(1024, 2, 204.8, 0.02, 4)),
                io::Rpc3TimeType::Response);
    std::ofstream csv(at("target_nan.csv"));
    csv << "time,SPINDLE1,SPINDLE2\n";
    for (int k = 0; k < 200; ++k) csv << k / 204.8 << "," << target(k, 0) << "," << (k == 57 ? std::string("nan") : std::to_string(target(k, 1))) << "\n";
    sysid::write_model_file(at("hinv.mat"), sysid::InverseFir(-2, std::vector<Eigen::MatrixXd>(5, Eigen::MatrixXd::Identity(2, 2)), 204.8));
  }
};

}  // namespace

TEST_F(DriveCli, IdentifyWritesAFileThatSolvesLikeIdentifyingOnTheSpot) {
  const auto id = drive_cli("identify --noise-drive " + at("noise.drv") + " --noise-response " + at("noise.rsp") +
                            " --taps 20 --gamma 0 -o " + at("forward.mat"));
  ASSERT_EQ(id.status, 0) << id.output;
  EXPECT_NE(id.output.find("wrote " + at("forward.mat")), std::string::npos) << id.output;
  const limits::ForwardModelFile f = limits::read_forward_model_file(at("forward.mat"));
  // Noise-free and plain least squares: the plant's own taps.
  const limits::ForwardModel plant = resonant_rig(2, 2, 20);
  double worst = 0.0;
  for (int i = 0; i <= 20; ++i) worst = std::max(worst, (f.model.tap(i) - plant.tap(i)).cwiseAbs().maxCoeff());
  EXPECT_LT(worst, 1e-6);
  EXPECT_EQ(f.model.drive_channels()[1].name, "ACT2");
  EXPECT_EQ(f.fit.train_samples + f.fit.holdout_samples, 6144);

  const auto from_file = drive_cli("solve --forward-model " + at("forward.mat") + " --target " + at("target.rsp") +
                                   " --limits none -o " + at("from_file.drv"));
  ASSERT_EQ(from_file.status, 0) << from_file.output;
  const auto on_the_spot = drive_cli("solve --noise-drive " + at("noise.drv") + " --noise-response " + at("noise.rsp") +
                                     " --taps 20 --gamma 0 --target " + at("target.rsp") + " --limits none -o " +
                                     at("on_the_spot.drv"));
  ASSERT_EQ(on_the_spot.status, 0) << on_the_spot.output;
  const auto a = io::read_rpc3(at("from_file.drv")).history, b = io::read_rpc3(at("on_the_spot.drv")).history;
  ASSERT_EQ(a.samples(), 1024);
  EXPECT_TRUE((a.data().array() == b.data().array()).all());
}

TEST_F(DriveCli, WrongFilesAndMismatchesAreNamedAndWriteNothing) {
  ASSERT_EQ(drive_cli("identify --noise-drive " + at("noise.drv") + " --noise-response " + at("noise.rsp") +
                      " --taps 20 -o " + at("forward_b.mat")).status, 0);
  struct Case {
    std::string args, expect;
  };
  const std::vector<Case> cases = {
      {"--forward-model " + at("hinv.mat") + " --target " + at("target.rsp"), "this is an inverse model"},
      {"--forward-model " + at("forward_b.mat") + " --target " + at("target3.rsp"), "the target has 3 channels"},
      {"--forward-model " + at("forward_b.mat") + " --target " + at("target_nan.csv"), "not a finite number"},
      {"--forward-model " + at("forward_b.mat") + " --noise-drive " + at("noise.drv") + " --noise-response " +
           at("noise.rsp") + " --target " + at("target.rsp"), "not both"},
      {"--forward-model " + at("forward_b.mat") + " --taps 10 --target " + at("target.rsp"), "already identified"},
      {"--noise-drive " + at("noise.drv") + " --target " + at("target.rsp"), "go together"},
      {"--forward-model " + at("noise.drv") + " --target " + at("target.rsp"), "noise.drv"},
  };
  for (const Case& c : cases) {
    fs::remove(at("out.drv"));
    const auto r = drive_cli("solve " + c.args + " --limits none -o " + at("out.drv"));
    EXPECT_EQ(r.status, 1) << c.args << "\n" << r.output;
    EXPECT_NE(r.output.find(c.expect), std::string::npos) << c.args << "\n" << r.output;
    EXPECT_FALSE(fs::exists(at("out.drv"))) << c.args;
    EXPECT_FALSE(fs::exists(at("out.unconstrained.drv"))) << c.args;
  }
  // Taps the noise run cannot determine: the advice fits this command's options.
  const auto singular = drive_cli("identify --noise-drive " + at("band.drv") + " --noise-response " + at("band.rsp") +
                                  " --taps 20 --gamma 0 -o " + at("never.mat"));
  EXPECT_EQ(singular.status, 1) << singular.output;
  EXPECT_NE(singular.output.find("raise --gamma above 0"), std::string::npos) << singular.output;
  EXPECT_FALSE(fs::exists(at("never.mat")));
  // A wrong kind of file to identify from writes no model either.
  const auto r = drive_cli("identify --noise-drive " + at("noise.drv") + " --noise-response " + at("target3.rsp") +
                           " -o " + at("never.mat"));
  EXPECT_NE(r.status, 0) << r.output;
  EXPECT_FALSE(fs::exists(at("never.mat")));
}

TEST_F(DriveCli, InfeasibleLimitsAndNonConvergenceKeepTheUnconstrainedDrive) {
  ASSERT_EQ(drive_cli("identify --noise-drive " + at("noise.drv") + " --noise-response " + at("noise.rsp") +
                      " --taps 20 -o " + at("forward_c.mat")).status, 0);
  const std::string base = "solve --forward-model " + at("forward_c.mat") + " --target " + at("target.rsp") + " ";
  struct Case {
    std::string args, expect;
  };
  const std::vector<Case> cases = {
      // stroke 0: no room to move, in any mode
      {"--limits optimize --stroke 0 --velocity 1 --acceleration 100", "infeasible limits"},
      {"--limits clip --stroke 0.05 --velocity -1 --acceleration 100", "max_velocity_m_s"},
      // Ipopt stopped after one iteration with the stroke binding
      {"--limits optimize --stroke 0.004 --velocity 1 --acceleration 1000 --max-iterations 1", "did not converge"},
  };
  for (const Case& c : cases) {
    fs::remove(at("lim.drv"));
    fs::remove(at("lim.unconstrained.drv"));
    const auto r = drive_cli(base + c.args + " -o " + at("lim.drv"));
    EXPECT_EQ(r.status, 4) << c.args << "\n" << r.output;
    EXPECT_NE(r.output.find(c.expect), std::string::npos) << c.args << "\n" << r.output;
    EXPECT_NE(r.output.find("lim.unconstrained.drv"), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(at("lim.drv"))) << c.args;
    ASSERT_TRUE(fs::exists(at("lim.unconstrained.drv"))) << c.args;
    EXPECT_EQ(io::read_rpc3(at("lim.unconstrained.drv")).history.samples(), 1024);
  }
  // The same limits met: the constrained drive is written and respects them.
  fs::remove(at("lim.unconstrained.drv"));
  const auto ok = drive_cli(base + "--limits optimize --stroke 0.004 --velocity 1 --acceleration 1000 -o " + at("lim.drv"));
  ASSERT_EQ(ok.status, 0) << ok.output;
  EXPECT_NE(ok.output.find("constrained (Ipopt)"), std::string::npos) << ok.output;
  EXPECT_LE(io::read_rpc3(at("lim.drv")).history.data().cwiseAbs().maxCoeff(), 0.004 * (1 + 1e-4));
  EXPECT_FALSE(fs::exists(at("lim.unconstrained.drv")));
}
