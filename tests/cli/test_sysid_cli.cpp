// `rigdrive sysid` and `rigdrive model show` run as a rig engineer would: a noise run through a
// known plant is identified from RPC III files, the fit table is printed, the model file is read
// back by this project, by `model show --csv` and by scipy.io.loadmat, and every bad input the
// issue lists stops with a message that says what is wrong, leaving no model file behind.

#include "rigdrive/io/csv.hpp"
#include "rigdrive/io/rpc3.hpp"
#include "rigdrive/signal/metrics.hpp"
#include "rigdrive/signal/time_history.hpp"
#include "rigdrive/sysid/model_file.hpp"

#include "run_program.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

namespace {

using SysidCliRun = rigdrive::test::ProgramRun;

SysidCliRun run(const std::string& program, const std::string& args) { return rigdrive::test::run_program(program + " " + args); }

SysidCliRun rigdrive_cli(const std::string& args) { return run(std::string(RIGDRIVE_BINARY_DIR) + "/bin/rigdrive", args); }

const std::string work_dir = ::testing::TempDir() + "/sysid_cli";

std::string path(const std::string& name) { return work_dir + "/" + name; }

using rigdrive::signal::ChannelInfo;
using rigdrive::signal::TimeHistory;

constexpr double kRate = 204.8;

// A two-actuator rig, each response a short minimum-phase FIR of both drives (units m, m/s^2),
// excited by white noise: its inverse is well determined by a few dozen taps.
struct NoiseRun {
  TimeHistory drive, response;
};

NoiseRun noise_run(Eigen::Index samples) {
  std::mt19937 gen(17);
  std::normal_distribution<double> dist(0.0, 0.01);
  Eigen::MatrixXd c(samples, 2);
  for (Eigen::Index i = 0; i < c.size(); ++i) c.data()[i] = dist(gen);
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(samples, 2);
  auto at = [&](Eigen::Index k, Eigen::Index ch) { return k >= 0 ? c(k, ch) : 0.0; };  // at rest before
  for (Eigen::Index k = 0; k < samples; ++k) {
    a(k, 0) = 9.0 * at(k, 0) - 4.0 * at(k - 1, 0) + 1.0 * at(k - 2, 1);
    a(k, 1) = 7.0 * at(k, 1) - 2.0 * at(k - 1, 1) + 1.5 * at(k - 1, 0);
  }
  return {TimeHistory({{"LF_ACT", "m"}, {"RF_ACT", "m"}}, kRate, c),
          TimeHistory({{"LF_SPINDLE_Z", "m/s^2"}, {"RF_SPINDLE_Z", "m/s^2"}}, kRate, a)};
}

class SysidCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    std::filesystem::create_directories(work_dir);
    const NoiseRun nr = noise_run(4096);
    rigdrive::io::Rpc3WriteOptions drv, rsp;
    drv.floating_point = rsp.floating_point = true;  // the plant, not 16-bit quantization, sets the fit
    drv.time_type = rigdrive::io::Rpc3TimeType::Drive;
    rsp.time_type = rigdrive::io::Rpc3TimeType::Response;
    rigdrive::io::write_rpc3(path("noise.drv"), nr.drive, drv);
    rigdrive::io::write_rpc3(path("noise.rsp"), nr.response, rsp);
  }

  static SysidCliRun sysid(const std::string& drive, const std::string& response, const std::string& extra,
                           const std::string& model) {
    return rigdrive_cli("sysid --drive " + drive + " --response " + response + " " + extra + " -o " + model);
  }

  // A failing run: non-zero status, `expect` in its message, no model file.
  static void expect_refused(const std::string& drive, const std::string& response, const std::string& extra,
                             const std::string& expect) {
    const std::string model = path("refused.mat");
    std::filesystem::remove(model);
    const SysidCliRun r = sysid(drive, response, extra, model);
    EXPECT_NE(r.status, 0) << r.output;
    EXPECT_NE(r.output.find(expect), std::string::npos) << "expected '" << expect << "' in:\n" << r.output;
    EXPECT_FALSE(std::filesystem::exists(model)) << "a refused run wrote " << model;
    // Nor its temporary: the atomic writer must not have begun.
    for (const auto& e : std::filesystem::directory_iterator(work_dir)) {
      EXPECT_EQ(e.path().filename().string().find("refused.mat"), std::string::npos) << e.path();
    }
  }
};

}  // namespace

TEST_F(SysidCli, PrintsTheFitTableAndWritesAModelEveryReaderOpens) {
  const std::string model = path("plant.mat");
  std::filesystem::remove(model);
  SysidCliRun r = sysid(path("noise.drv"), path("noise.rsp"), "--kmin -4 --kmax 24 --reg ridge --gamma 1e-6", model);
  ASSERT_EQ(r.status, 0) << r.output;
  for (const char* want : {"inverse FIR: 2 drives x 2 responses, lags -4..24 (29 taps)", "ridge", "train MSE",
                           "held-out MSE", "LF_ACT", "RF_ACT", "average", "wrote"}) {
    EXPECT_NE(r.output.find(want), std::string::npos) << "missing '" << want << "' in:\n" << r.output;
  }
  ASSERT_TRUE(std::filesystem::exists(model));

  // This project's reader: the model inverts the plant it was identified on, held-out part included.
  const auto file = rigdrive::sysid::read_model_file(model);
  ASSERT_EQ(file.model.drives(), 2);
  ASSERT_EQ(file.model.responses(), 2);
  EXPECT_EQ(file.model.kmin(), -4);
  EXPECT_EQ(file.model.kmax(), 24);
  EXPECT_DOUBLE_EQ(file.model.sample_rate(), kRate);
  EXPECT_EQ(file.model.drive_channels()[1].name, "RF_ACT");
  EXPECT_EQ(file.model.response_channels()[0].unit, "m/s^2");
  EXPECT_EQ(file.holdout_samples, 819);  // the default --holdout 0.2 of 4096
  ASSERT_EQ(file.holdout_mse.size(), 2);
  const NoiseRun nr = noise_run(4096);
  const Eigen::MatrixXd predicted = file.model.apply(nr.response.data());
  const Eigen::VectorXd ratio = rigdrive::signal::rms_error_ratio(nr.drive.data(), predicted);
  EXPECT_LT(ratio.maxCoeff(), 1e-3) << ratio.transpose();

  // `model show`: the summary names every path; --csv holds every tap.
  r = rigdrive_cli("model show " + model);
  ASSERT_EQ(r.status, 0) << r.output;
  for (const char* want : {"rigdrive.inverse_fir version 1", "2 drives x 2 responses, lags -4..24", "LF_SPINDLE_Z",
                           "RF_SPINDLE_Z", "held-out MSE"}) {
    EXPECT_NE(r.output.find(want), std::string::npos) << "missing '" << want << "' in:\n" << r.output;
  }
  r = rigdrive_cli("model show " + model + " --csv");
  ASSERT_EQ(r.status, 0) << r.output;
  {
    std::ofstream(path("plant_taps.csv")) << r.output;
  }
  std::istringstream csv(r.output);
  std::string header;
  std::getline(csv, header);
  EXPECT_EQ(header, "lag,time_s,LF_ACT<-LF_SPINDLE_Z,LF_ACT<-RF_SPINDLE_Z,RF_ACT<-LF_SPINDLE_Z,RF_ACT<-RF_SPINDLE_Z");
  int rows = 0;
  for (std::string line; std::getline(csv, line);) ++rows;
  EXPECT_EQ(rows, 29);

  // scipy.io.loadmat, without this project's code, finds the same taps as `model show --csv`
  // (printed with 17 digits, so equal to the last bit) and applies them as the file's own
  // description says to reproduce the drive.
  const std::string script = path("check_cli_model.py");
  {
    std::ofstream py(script);
    py << R"(import sys
import numpy as np
import scipy.io
m = scipy.io.loadmat(sys.argv[1])
H, lags = m["Hinv"], m["lags"][0]
assert str(m["rigdrive_format"][0]) == "rigdrive.inverse_fir"
assert H.shape == (2, 2, 29), H.shape
assert list(lags) == list(range(-4, 25)), lags
assert [s.rstrip() for s in m["drive_names"]] == ["LF_ACT", "RF_ACT"]
csv = np.loadtxt(sys.argv[2], delimiter=",", skiprows=1, ndmin=2)
assert np.array_equal(csv[:, 0], lags)
for p in range(29):
    assert np.array_equal(csv[p, 2:].reshape(2, 2), H[:, :, p]), p
a = np.loadtxt(sys.argv[3], delimiter=",", skiprows=1, ndmin=2)[:, 1:]
c = np.loadtxt(sys.argv[4], delimiter=",", skiprows=1, ndmin=2)[:, 1:]
pred = np.zeros_like(c)
L = a.shape[0]
for p, lag in enumerate(int(x) for x in lags):
    if lag >= 0:
        pred[lag:] += a[:L - lag] @ H[:, :, p].T
    else:
        pred[:L + lag] += a[-lag:] @ H[:, :, p].T
ratio = np.sqrt(((pred - c) ** 2).mean(axis=0) / (c ** 2).mean(axis=0))
assert ratio.max() < 1e-3, ratio
print("scipy ok")
)";
  }
  rigdrive::io::write_csv(path("noise_response.csv"), nr.response);
  rigdrive::io::write_csv(path("noise_drive.csv"), nr.drive);
  r = run(RIGDRIVE_SYSTEM_PYTHON, script + " " + model + " " + path("plant_taps.csv") + " " +
                                      path("noise_response.csv") + " " + path("noise_drive.csv"));
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("scipy ok"), std::string::npos) << r.output;
}

TEST_F(SysidCli, TheFrfBaselineWritesAModelToo) {
  const std::string model = path("frf.mat");
  std::filesystem::remove(model);
  const SysidCliRun r = sysid(path("noise.drv"), path("noise.rsp"), "--kmin -16 --kmax 48 --method frf --segment 256",
                              model);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("FRF inverse (H1"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("mean coherence"), std::string::npos) << r.output;
  const auto file = rigdrive::sysid::read_model_file(model);
  EXPECT_EQ(file.model.taps(), 65);
}

TEST_F(SysidCli, DriveAndResponseOfDifferentLengthsOrRatesAreRefused) {
  const NoiseRun nr = noise_run(4096);
  rigdrive::io::Rpc3WriteOptions o;
  o.floating_point = true;
  rigdrive::io::write_rpc3(path("short.rsp"), nr.response.segment(0, 4000), o);
  expect_refused(path("noise.drv"), path("short.rsp"), "--kmin -4 --kmax 24",
                 "drive and response lengths differ: 4096 vs 4000 samples");
  const TimeHistory slow(nr.response.channel_infos(), 200.0, nr.response.data());
  rigdrive::io::write_rpc3(path("slow.rsp"), slow, o);
  expect_refused(path("noise.drv"), path("slow.rsp"), "--kmin -4 --kmax 24", "sample rates differ");
}

TEST_F(SysidCli, NonFiniteSamplesAreRefused) {
  // RPC III cannot hold a NaN; a CSV export from a spreadsheet can.
  const NoiseRun nr = noise_run(600);
  rigdrive::io::write_csv(path("drive.csv"), nr.drive);
  std::string text = rigdrive::io::format_csv(nr.response);
  const std::size_t line = text.find('\n', text.find('\n', text.find('\n') + 1) + 1);  // after sample 1
  const std::size_t comma = text.find(',', line);
  text.replace(comma + 1, text.find(',', comma + 1) - comma - 1, "nan");
  std::ofstream(path("nan.csv")) << text;
  expect_refused(path("drive.csv"), path("nan.csv"), "--kmin -4 --kmax 24", "not a finite number");
}

TEST_F(SysidCli, TooFewSamplesForTheTapsAreRefused) {
  // 80 % of 4096 samples cannot determine 2 x 2001 taps per drive.
  expect_refused(path("noise.drv"), path("noise.rsp"), "--kmin -1000 --kmax 1000", "too few samples");
}

TEST_F(SysidCli, ASingularSystemIsRefusedWithARegularizerSuggested) {
  // Two identical response channels: their taps can trade against each other freely.
  const NoiseRun nr = noise_run(4096);
  Eigen::MatrixXd twin(4096, 2);
  twin << nr.response.data().col(0), nr.response.data().col(0);
  rigdrive::io::Rpc3WriteOptions o;
  o.floating_point = true;
  rigdrive::io::write_rpc3(path("twin.rsp"),
                           TimeHistory({{"LF_SPINDLE_Z", "m/s^2"}, {"LF_COPY_Z", "m/s^2"}}, kRate, twin), o);
  expect_refused(path("noise.drv"), path("twin.rsp"), "--kmin -4 --kmax 24", "singular");
  expect_refused(path("noise.drv"), path("twin.rsp"), "--kmin -4 --kmax 24", "--reg ridge");
  // With a regularizer the same input is fine.
  const std::string model = path("twin.mat");
  const SysidCliRun r = sysid(path("noise.drv"), path("twin.rsp"), "--kmin -4 --kmax 24 --reg ridge --gamma 1", model);
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(std::filesystem::exists(model));
}

TEST_F(SysidCli, ImpossibleParametersAreRefused) {
  const std::string d = path("noise.drv"), s = path("noise.rsp");
  expect_refused(d, s, "--kmin 10 --kmax 5", "kmin (10) is above kmax (5)");
  expect_refused(d, s, "--kmin -4 --kmax 24 --gamma lots", "--gamma must be a number or 'auto', got 'lots'");
  expect_refused(d, s, "--kmin -4 --kmax 24 --gamma 1", "gamma was given but the regularizer is 'none'");
  expect_refused(d, s, "--kmin -4 --kmax 24 --method svr", "--method must be fir or frf, got 'svr'");
  expect_refused(d, s, "--kmin -4 --kmax 24 --holdout 0.95", "held-out fraction");
  expect_refused(path("missing.drv"), s, "--kmin -4 --kmax 24", "missing.drv");
}

TEST_F(SysidCli, ModelShowRefusesAFileThatIsNoModel) {
  const SysidCliRun r = rigdrive_cli("model show " + path("noise.drv"));
  EXPECT_NE(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("noise.drv"), std::string::npos) << r.output;
}
