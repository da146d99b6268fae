// `rigdrive train` run as a rig engineer would: a noise run through the nonlinear trailer (tire
// liftoff, servo saturation, asymmetric damping), its linear inverse from `rigdrive sysid`, then
// psi fitted on what the linear part leaves. The composite model must leave less drive residual
// than the linear part on the held-out end of the record, computed here from the written file
// (not taken from the program's own table); `model show` shows psi; and every bad input stops
// with a message naming what and where, writing nothing.

#include "rigdrive/campaign/offline_rig.hpp"
#include "rigdrive/control/composite_file.hpp"
#include "rigdrive/io/rpc3.hpp"
#include "rigdrive/signal/excitation.hpp"
#include "rigdrive/sim/trailer.hpp"
#include "rigdrive/sysid/model_file.hpp"

#include "run_program.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

namespace {

using rigdrive::signal::TimeHistory;
using rigdrive::test::ProgramRun;

const std::string work_dir = ::testing::TempDir() + "/train_cli";
std::string path(const std::string& name) { return work_dir + "/" + name; }

ProgramRun rigdrive_cli(const std::string& args) {
  return rigdrive::test::run_program(std::string(RIGDRIVE_BINARY_DIR) + "/bin/rigdrive " + args);
}

std::string slurp(const std::string& file) {
  std::ifstream in(file, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void write_record(const std::string& file, const TimeHistory& h, rigdrive::io::Rpc3TimeType type) {
  rigdrive::io::Rpc3WriteOptions o;
  o.floating_point = true;  // the plant, not 16-bit quantization, sets the fit
  o.time_type = type;
  rigdrive::io::write_rpc3(file, h, o);
}

Eigen::VectorXd rms_rows(const Eigen::MatrixXd& x, Eigen::Index first, Eigen::Index count) {
  return (x.middleRows(first, count).colwise().squaredNorm() / static_cast<double>(count)).cwiseSqrt().transpose();
}

void write_rows(const std::string& file, const Eigen::MatrixXd& m) {
  std::ofstream out(file);
  out.precision(17);
  for (Eigen::Index r = 0; r < m.rows(); ++r) {
    for (Eigen::Index c = 0; c < m.cols(); ++c) out << (c ? " " : "") << m(r, c);
    out << "\n";
  }
}

constexpr const char* kTrain = "--points 1500 --window -6:6:2 -q";

class TrainCli : public ::testing::Test {
 protected:
  static inline TimeHistory noise, response;
  static inline ProgramRun first_training{-1, ""};

  static void SetUpTestSuite() {
    std::filesystem::create_directories(work_dir);
    // 60 s of the demo's noise shape (flat velocity above 5 Hz) at a steady +-10 mm: stationary,
    // so the held-out end is drawn from what psi was trained on (a rising level would make it
    // an extrapolation to amplitudes psi never saw). On the nonlinear trailer the linear inverse
    // then leaves about 15 % of the drive unexplained, on the linear one 6 %.
    rigdrive::signal::ExcitationSpec s;
    s.duration_s = 60.0;
    s.shape = rigdrive::signal::ExcitationShape::FlatVelocity;
    s.start_level = s.end_level = 0.01;
    s.names = {"LEFT_ACT", "RIGHT_ACT"};
    noise = rigdrive::signal::generate_excitation(s);
    rigdrive::campaign::OfflineRig rig(std::make_unique<rigdrive::sim::TrailerAxle>(rigdrive::sim::TrailerParams{}));
    response = rig.play(noise);
    write_record(path("noise.drv"), noise, rigdrive::io::Rpc3TimeType::Drive);
    write_record(path("noise.rsp"), response, rigdrive::io::Rpc3TimeType::Response);
    const ProgramRun id = rigdrive_cli("sysid --drive " + path("noise.drv") + " --response " + path("noise.rsp") +
                                       " --kmin -100 --kmax 200 --reg band --f-low 0.5 --f-up 50 --gamma 1e-3 -o " + path("hinv.mat"));
    ASSERT_EQ(id.status, 0) << id.output;
    first_training = rigdrive_cli("train --model " + path("hinv.mat") + " --drive " + path("noise.drv") + " --response " +
                                  path("noise.rsp") + " " + kTrain + " -o " + path("composite.mat"));
  }

  // A failing run: non-zero status, `expect` in its message, and the output file untouched.
  static void expect_refused(const std::string& args, const std::string& expect) {
    const std::string out = path("refused.mat");
    std::filesystem::remove(out);
    const ProgramRun r = rigdrive_cli("train " + args + " -o " + out);
    EXPECT_NE(r.status, 0) << r.output;
    EXPECT_NE(r.output.find(expect), std::string::npos) << "expected '" << expect << "' in:\n" << r.output;
    EXPECT_FALSE(std::filesystem::exists(out)) << "a refused run wrote " << out;
    for (const auto& e : std::filesystem::directory_iterator(work_dir)) {
      EXPECT_EQ(e.path().filename().string().find("refused.mat"), std::string::npos) << "temporary left: " << e.path();
    }
  }
  static std::string record(const std::string& drive = path("noise.drv"), const std::string& rsp = path("noise.rsp")) {
    return "--model " + path("hinv.mat") + " --drive " + drive + " --response " + rsp;
  }
};

}  // namespace

TEST_F(TrainCli, CompositeLeavesLessHeldOutResidualThanTheLinearPart) {
  const ProgramRun& r = first_training;
  ASSERT_EQ(r.status, 0) << r.output;
  for (const char* want : {"dual objective", "iterations", "support vectors", "time", "held-out end", "training part",
                           "LEFT_ACT", "wrote"}) {
    EXPECT_NE(r.output.find(want), std::string::npos) << "missing '" << want << "' in:\n" << r.output;
  }
  const auto file = rigdrive::control::read_composite_file(path("composite.mat"));
  ASSERT_TRUE(file.psi.has_value());
  EXPECT_EQ(file.psi->window.first_lag, -6);
  EXPECT_EQ(file.psi->window.stride, 2);
  EXPECT_EQ(file.psi->model.n_inputs(), 14);  // 7 lags x 2 response channels
  EXPECT_EQ(file.psi_fit.points, 1500);
  // The linear part is the sysid model, unchanged.
  const auto hinv = rigdrive::sysid::read_model_file(path("hinv.mat"));
  EXPECT_EQ(file.linear.model.kmin(), -100);
  for (int k = -100; k <= 200; ++k) EXPECT_TRUE((file.linear.model.tap(k).array() == hinv.model.tap(k).array()).all()) << k;
  EXPECT_EQ(file.linear.regularizer, hinv.regularizer);

  // The fit recomputed from the file: psi saw nothing of the record's last 20 %.
  // From the files as written (float32 samples), as the program read them.
  const TimeHistory drive = rigdrive::io::read_rpc3(path("noise.drv")).history;
  const TimeHistory recorded = rigdrive::io::read_rpc3(path("noise.rsp")).history;
  const Eigen::Index L = drive.samples(), held = static_cast<Eigen::Index>(std::floor(0.2 * static_cast<double>(L)));
  const Eigen::MatrixXd linear_residual = drive.data() - file.linear.model.apply(recorded.data());
  const Eigen::MatrixXd composite_residual = drive.data() - file.inverse().drive_for(recorded).data();
  const Eigen::VectorXd linear_rms = rms_rows(linear_residual, L - held, held);
  const Eigen::VectorXd composite_rms = rms_rows(composite_residual, L - held, held);
  for (Eigen::Index c = 0; c < 2; ++c) {
    EXPECT_LT(composite_rms[c], 0.95 * linear_rms[c]) << "drive channel " << c << ": psi should explain part of the residual";
    EXPECT_NEAR(file.psi_fit.composite_holdout_rms[c], composite_rms[c], 1e-9 * linear_rms[c]);
    EXPECT_NEAR(file.psi_fit.linear_holdout_rms[c], linear_rms[c], 1e-9 * linear_rms[c]);
  }
  // scipy alone evaluates the trained file as its header documents it, on the held-out end.
  const Eigen::Index n = 400, first = L - n;
  const TimeHistory a = recorded.segment(first, n);
  write_rows(path("scipy_response.txt"), a.data());
  write_rows(path("scipy_psi.txt"), file.psi->predict(a.data()));
  write_rows(path("scipy_drive.txt"), file.inverse().drive_for(a).data());
  const ProgramRun py = rigdrive::test::run_program(std::string(RIGDRIVE_SYSTEM_PYTHON) + " " + RIGDRIVE_SOURCE_DIR +
                                                    "/tests/control/composite_file_check.py " + path("composite.mat") + " " +
                                                    path("scipy_response.txt") + " " + path("scipy_psi.txt") + " " +
                                                    path("scipy_drive.txt"));
  EXPECT_EQ(py.status, 0) << py.output;
  EXPECT_NE(py.output.find("scipy ok"), std::string::npos) << py.output;
  std::printf("held-out drive residual RMS, linear part alone / composite: %.4g / %.4g and %.4g / %.4g\n", linear_rms[0],
              composite_rms[0], linear_rms[1], composite_rms[1]);
}

TEST_F(TrainCli, ACompositeModelIsRetrainedWithItsPsiReplaced) {
  ASSERT_EQ(first_training.status, 0) << first_training.output;
  const std::string out = path("retrained.mat");
  const ProgramRun r = rigdrive_cli("train --model " + path("composite.mat") + " --drive " + path("noise.drv") +
                                    " --response " + path("noise.rsp") + " --points 300 --window -4:4:4 --holdout 0 -q -o " + out);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("its psi is replaced"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("held-out end"), std::string::npos) << "no held-out part with --holdout 0:\n" << r.output;
  const auto before = rigdrive::control::read_composite_file(path("composite.mat"));
  const auto after = rigdrive::control::read_composite_file(out);
  ASSERT_TRUE(after.psi.has_value());
  EXPECT_EQ(after.psi->model.n_inputs(), 6);  // lags -4, 0, 4 on 2 channels: the input dimension is a choice
  EXPECT_EQ(after.psi_fit.holdout_samples, 0);
  EXPECT_EQ(after.psi_fit.linear_holdout_rms.size(), 0);
  for (int k = -100; k <= 200; ++k) EXPECT_TRUE((after.linear.model.tap(k).array() == before.linear.model.tap(k).array()).all());
}

TEST_F(TrainCli, ModelShowPrintsPsiOfACompositeModel) {
  ASSERT_EQ(first_training.status, 0) << first_training.output;
  ProgramRun r = rigdrive_cli("model show " + path("composite.mat"));
  ASSERT_EQ(r.status, 0) << r.output;
  for (const char* want : {"rigdrive.inverse_fir version 1", "psi: rigdrive.composite_psi version 1", "lags -6..6 step 2",
                           "14 inputs", "kernel rbf", "support vectors", "held compos.", "LEFT_ACT"}) {
    EXPECT_NE(r.output.find(want), std::string::npos) << "missing '" << want << "' in:\n" << r.output;
  }
  r = rigdrive_cli("model show " + path("hinv.mat"));
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("psi: none"), std::string::npos) << r.output;
}

TEST_F(TrainCli, BadInputSaysWhatAndWhereAndWritesNothing) {
  // Not a model: an RPC III file given as --model; a missing file.
  expect_refused("--model " + path("noise.drv") + " --drive " + path("noise.drv") + " --response " + path("noise.rsp"),
                 path("noise.drv") + ": not a MAT file");
  expect_refused("--model " + path("nothing.mat") + " --drive " + path("noise.drv") + " --response " + path("noise.rsp"),
                 "nothing.mat");
  // Channel counts and rates that do not match the model.
  TimeHistory three(rigdrive::signal::numbered_channels(3, "m", "ACT"), noise.sample_rate(), noise.samples());
  three.data().leftCols(2) = noise.data();
  write_record(path("three.drv"), three, rigdrive::io::Rpc3TimeType::Drive);
  write_record(path("three.rsp"), three, rigdrive::io::Rpc3TimeType::Response);
  expect_refused(record(path("three.drv")), "--drive " + path("three.drv") + ": 3 channels, the model " + path("hinv.mat") +
                                                " has 2 drive channels");
  expect_refused(record(path("noise.drv"), path("three.rsp")), "--response " + path("three.rsp") + ": 3 channels");
  const TimeHistory fast(noise.channel_infos(), 2.0 * noise.sample_rate(), noise.data());
  write_record(path("fast.drv"), fast, rigdrive::io::Rpc3TimeType::Drive);
  write_record(path("fast.rsp"), TimeHistory(response.channel_infos(), 2.0 * noise.sample_rate(), response.data()),
               rigdrive::io::Rpc3TimeType::Response);
  expect_refused(record(path("fast.drv")), "--drive " + path("fast.drv") + ": sampled at 409.6");
  expect_refused(record(path("noise.drv"), path("fast.rsp")), "--response " + path("fast.rsp") + ": sampled at 409.6");
  write_record(path("short.rsp"), response.segment(0, 1000), rigdrive::io::Rpc3TimeType::Response);
  expect_refused(record(path("noise.drv"), path("short.rsp")), "they must be one record");
  // Windows: empty, malformed, no stride.
  expect_refused(record() + " --window=8:-8:2", "--window '8:-8:2': the last lag -8 is below the first 8: the window is empty");
  expect_refused(record() + " --window 8:x:2", "--window '8:x:2': must be FIRST:LAST:STRIDE");
  expect_refused(record() + " --window 1:2", "--window '1:2': must be FIRST:LAST:STRIDE");
  expect_refused(record() + " --window=-4:4:0", "--window '-4:4:0': the stride must be >= 1");
  // The SVR's parameters.
  expect_refused(record() + " --C 0", "--C must be a finite number > 0");
  expect_refused(record() + " --C -1", "--C must be a finite number > 0");
  expect_refused(record() + " --eps -0.1", "--eps must be a finite number >= 0");
  expect_refused(record() + " --kernel sigmoid", "--kernel: unknown kernel 'sigmoid'");
  expect_refused(record() + " --p 3", "--p: unsupported loss norm p = '3'");
  expect_refused(record() + " --holdout 0.95", "--holdout must lie in [0, 0.9)");
  expect_refused(record() + " --points 5", "--points must be");
}

TEST_F(TrainCli, ARefusedRunLeavesAnExistingOutputAsItWas) {
  const std::string out = path("kept.mat");
  std::ofstream(out) << "the previous model";
  const ProgramRun r = rigdrive_cli("train " + record() + " --C -1 -o " + out);
  EXPECT_NE(r.status, 0) << r.output;
  EXPECT_EQ(slurp(out), "the previous model");
}
