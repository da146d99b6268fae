// The composite model file (control/composite_file.hpp): a round trip keeps every number to the
// bit, a linear-only reader still reads Hinv from it, scipy.io.loadmat alone evaluates psi and the
// composite drive as the header documents them and matches ours to 1e-10, and every malformed
// variable is refused with the file's and the variable's name.

#include "rigdrive/control/composite_file.hpp"
#include "rigdrive/sysid/mat5.hpp"

#include "run_program.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <random>
#include <string>

namespace {

using namespace rigdrive;
using sysid::mat5::Variable;

const std::string work_dir = ::testing::TempDir() + "/composite_file";
std::string path(const std::string& name) { return work_dir + "/" + name; }

Eigen::MatrixXd random_matrix(std::mt19937& gen, Eigen::Index rows, Eigen::Index cols, double sd = 1.0) {
  std::normal_distribution<double> dist(0.0, sd);
  Eigen::MatrixXd m(rows, cols);
  for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = dist(gen);
  return m;
}

// A non-square rig (2 actuators, 3 responses), lags -3..5, with channel names, scales and a fit.
sysid::InverseFir linear_part() {
  std::mt19937 gen(3);
  std::vector<Eigen::MatrixXd> taps;
  for (int k = -3; k <= 5; ++k) taps.push_back(random_matrix(gen, 2, 3, 0.1));
  sysid::InverseFir h(-3, std::move(taps), 204.8);
  h.drive_channels() = {{"LEFT_ACT", "m"}, {"RIGHT_ACT", "m"}};
  h.response_channels() = {{"LEFT_SPINDLE_Z", "m/s^2"}, {"RIGHT_SPINDLE_Z", "m/s^2"}, {"BODY_ROLL", "rad/s^2"}};
  h.drive_scale() = Eigen::Vector2d(0.011, 0.012);
  h.response_scale() = Eigen::Vector3d(4.5, 4.7, 1.25);
  return h;
}

sysid::FitReport linear_fit() {
  sysid::FitReport f;
  f.regularizer = "ridge";
  f.gamma = 1e-3;
  f.train_samples = 4000;
  f.holdout_samples = 1000;
  f.train_mse = Eigen::Vector2d(1.5e-6, 1.7e-6);
  f.holdout_mse = Eigen::Vector2d(2.5e-6, 2.7e-6);
  return f;
}

// psi made by hand, every field a different, awkward number (no training needed to test a file).
control::NonlinearPart psi_part(svr::KernelType kernel, svr::LossNorm p, Eigen::Index support_vectors = 40) {
  std::mt19937 gen(11);
  control::NonlinearPart psi;
  psi.window = {-4, 2, 3};  // lags -4, -1, 2 on 3 channels: 9 inputs
  const Eigen::Index inputs = 9;
  svr::Model& m = psi.model;
  m.kernel = {kernel, kernel == svr::KernelType::linear ? 0.0 : 1.0 / 7.0, 0.37, 3};
  m.loss_norm = p;
  m.C = 1.7;
  m.epsilon = 0.05;
  m.standardization.mean = random_matrix(gen, inputs, 1, 0.3);
  m.standardization.scale = random_matrix(gen, inputs, 1).cwiseAbs().array() + 0.5;
  m.support_vectors = random_matrix(gen, support_vectors, inputs);
  m.coefficients = random_matrix(gen, support_vectors, 2, 0.4);
  m.bias = Eigen::Vector2d(0.0123456789012345678, -0.3);
  psi.target_scale = Eigen::Vector2d(0.0021, 0.0034);
  return psi;
}

control::PsiFit psi_fit() {
  control::PsiFit f;
  f.record = "noise.drv + noise.rsp";
  f.train_samples = 4000;
  f.holdout_samples = 1000;
  f.points = 1500;
  f.dual_objective = -123.456789;
  f.gap = 9.9e-4;
  f.seconds = 3.25;
  f.iterations = 123456;
  f.converged = true;
  f.linear_train_rms = Eigen::Vector2d(1.1e-3, 1.2e-3);
  f.composite_train_rms = Eigen::Vector2d(0.9e-3, 1.0e-3);
  f.linear_holdout_rms = Eigen::Vector2d(1.3e-3, 1.4e-3);
  f.composite_holdout_rms = Eigen::Vector2d(1.15e-3, 1.25e-3);
  return f;
}

bool same(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() && (a.array() == b.array()).all();
}

signal::TimeHistory response_record(Eigen::Index samples) {
  std::mt19937 gen(23);
  return signal::TimeHistory(linear_part().response_channels(), 204.8, random_matrix(gen, samples, 3, 2.0));
}

std::vector<std::uint8_t> composite_bytes(const control::NonlinearPart& psi) {
  const sysid::FitReport lf = linear_fit();
  const control::PsiFit pf = psi_fit();
  return control::encode_composite_file(linear_part(), &lf, &psi, &pf);
}

// The file's variables with `edit` applied, re-encoded: a file some other tool might have written.
std::vector<std::uint8_t> edited(const std::function<void(std::vector<Variable>&)>& edit) {
  std::vector<Variable> vars = sysid::mat5::decode(composite_bytes(psi_part(svr::KernelType::rbf, svr::LossNorm::two)), "test");
  edit(vars);
  return sysid::mat5::encode(vars, "edited");
}

Variable& find(std::vector<Variable>& vars, const std::string& name) {
  for (auto& v : vars) {
    if (v.name == name) return v;
  }
  throw std::logic_error("no variable " + name);
}

void expect_refused(const std::vector<std::uint8_t>& bytes, const std::string& expect) {
  try {
    control::decode_composite_file(bytes, "bad.mat");
    ADD_FAILURE() << "accepted a file that should fail with: " << expect;
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.rfind("bad.mat: ", 0), 0u) << what;
    EXPECT_NE(what.find(expect), std::string::npos) << "expected '" << expect << "' in: " << what;
  }
}

void write_rows(const std::string& file, const Eigen::MatrixXd& m) {
  std::FILE* f = std::fopen(file.c_str(), "w");
  ASSERT_NE(f, nullptr) << file;
  for (Eigen::Index r = 0; r < m.rows(); ++r) {
    for (Eigen::Index c = 0; c < m.cols(); ++c) std::fprintf(f, "%s%.17g", c ? " " : "", m(r, c));
    std::fputc('\n', f);
  }
  std::fclose(f);
}

}  // namespace

TEST(CompositeFile, RoundTripKeepsEveryNumberAndTheBytes) {
  const control::NonlinearPart psi = psi_part(svr::KernelType::rbf, svr::LossNorm::two);
  const std::vector<std::uint8_t> bytes = composite_bytes(psi);
  const control::CompositeModelFile f = control::decode_composite_file(bytes, "composite.mat");
  const sysid::InverseFir h = linear_part();

  EXPECT_EQ(f.linear.model.kmin(), -3);
  for (int k = -3; k <= 5; ++k) EXPECT_TRUE(same(f.linear.model.tap(k), h.tap(k))) << k;
  EXPECT_EQ(f.linear.model.sample_rate(), 204.8);
  EXPECT_EQ(f.linear.model.response_channels()[2].name, "BODY_ROLL");
  EXPECT_EQ(f.linear.model.response_channels()[2].unit, "rad/s^2");
  EXPECT_TRUE(same(f.linear.model.drive_scale(), h.drive_scale()));
  EXPECT_TRUE(same(f.linear.model.response_scale(), h.response_scale()));
  EXPECT_EQ(f.linear.regularizer, "ridge");
  EXPECT_TRUE(same(f.linear.holdout_mse, linear_fit().holdout_mse));

  ASSERT_TRUE(f.psi.has_value());
  const control::NonlinearPart& got = *f.psi;
  EXPECT_EQ(got.window.first_lag, -4);
  EXPECT_EQ(got.window.last_lag, 2);
  EXPECT_EQ(got.window.stride, 3);
  EXPECT_EQ(got.model.kernel.type, svr::KernelType::rbf);
  EXPECT_EQ(got.model.kernel.gamma, psi.model.kernel.gamma);
  EXPECT_EQ(got.model.kernel.coef0, psi.model.kernel.coef0);
  EXPECT_EQ(got.model.kernel.degree, 3);
  EXPECT_EQ(got.model.loss_norm, svr::LossNorm::two);
  EXPECT_EQ(got.model.C, 1.7);
  EXPECT_EQ(got.model.epsilon, 0.05);
  EXPECT_TRUE(same(got.model.standardization.mean, psi.model.standardization.mean));
  EXPECT_TRUE(same(got.model.standardization.scale, psi.model.standardization.scale));
  EXPECT_TRUE(same(got.model.support_vectors, psi.model.support_vectors));
  EXPECT_TRUE(same(got.model.coefficients, psi.model.coefficients));
  EXPECT_TRUE(same(got.model.bias, psi.model.bias));
  EXPECT_TRUE(same(got.target_scale, psi.target_scale));

  const control::PsiFit want = psi_fit();
  EXPECT_EQ(f.psi_fit.record, want.record);
  EXPECT_EQ(f.psi_fit.train_samples, want.train_samples);
  EXPECT_EQ(f.psi_fit.holdout_samples, want.holdout_samples);
  EXPECT_EQ(f.psi_fit.points, want.points);
  EXPECT_EQ(f.psi_fit.dual_objective, want.dual_objective);
  EXPECT_EQ(f.psi_fit.gap, want.gap);
  EXPECT_EQ(f.psi_fit.seconds, want.seconds);
  EXPECT_EQ(f.psi_fit.iterations, want.iterations);
  EXPECT_TRUE(f.psi_fit.converged);
  EXPECT_TRUE(same(f.psi_fit.composite_holdout_rms, want.composite_holdout_rms));

  // The model it holds computes the same drive to the bit, and writing it again gives the same bytes.
  control::CompositeInverse original(h);
  original.set_nonlinear(psi);
  const signal::TimeHistory a = response_record(300);
  EXPECT_TRUE(same(f.inverse().drive_for(a).data(), original.drive_for(a).data()));
  const sysid::FitReport lf = control::linear_fit_of(f.linear);
  EXPECT_EQ(control::encode_composite_file(f.linear.model, &lf, &*f.psi, &f.psi_fit), bytes);

  // Through the file system too (atomic write, then read).
  std::filesystem::create_directories(work_dir);
  control::write_composite_file(path("roundtrip.mat"), f);
  EXPECT_EQ(control::read_composite_file(path("roundtrip.mat")).psi->model.coefficients, psi.model.coefficients);
}

TEST(CompositeFile, EveryKernelAndLossNormSurvivesAndNoSupportVectorIsAModel) {
  for (auto kernel : {svr::KernelType::rbf, svr::KernelType::polynomial, svr::KernelType::linear}) {
    for (auto p : {svr::LossNorm::one, svr::LossNorm::two, svr::LossNorm::infinity}) {
      const auto psi = psi_part(kernel, p);
      const auto f = control::decode_composite_file(composite_bytes(psi), "k.mat");
      EXPECT_EQ(f.psi->model.kernel.type, kernel);
      EXPECT_EQ(f.psi->model.loss_norm, p);
    }
  }
  // All Gamma_i zero (eps wider than every residual): psi is its bias alone.
  const auto empty = psi_part(svr::KernelType::rbf, svr::LossNorm::two, 0);
  const auto f = control::decode_composite_file(composite_bytes(empty), "empty.mat");
  EXPECT_EQ(f.psi->model.n_support_vectors(), 0);
  EXPECT_EQ(f.psi->model.standardization.mean.size(), 9);
  const signal::TimeHistory a = response_record(20);
  const Eigen::MatrixXd out = f.psi->predict(a.data());
  EXPECT_DOUBLE_EQ(out(7, 1), -0.3 * 0.0034);
}

TEST(CompositeFile, ALinearOnlyReaderReadsHinvAndAPlainFileHasNoPsi) {
  const auto bytes = composite_bytes(psi_part(svr::KernelType::rbf, svr::LossNorm::two));
  const sysid::ModelFile linear = sysid::decode_model_file(bytes, "composite.mat");
  for (int k = -3; k <= 5; ++k) EXPECT_TRUE(same(linear.model.tap(k), linear_part().tap(k))) << k;

  const sysid::FitReport lf = linear_fit();
  const auto plain = control::encode_composite_file(linear_part(), &lf, nullptr, nullptr);
  EXPECT_EQ(plain, sysid::encode_model_file(linear_part(), &lf));
  const auto f = control::decode_composite_file(plain, "hinv.mat");
  EXPECT_FALSE(f.psi.has_value());
  EXPECT_EQ(f.linear.model.taps(), 9);
}

TEST(CompositeFile, ScipyEvaluatesPsiAndTheDriveAsDocumented) {
  std::filesystem::create_directories(work_dir);
  const signal::TimeHistory a = response_record(64);
  write_rows(path("response.txt"), a.data());
  int checked = 0;
  for (auto [kernel, p] : {std::pair{svr::KernelType::rbf, svr::LossNorm::two}, {svr::KernelType::polynomial, svr::LossNorm::one},
                           {svr::KernelType::linear, svr::LossNorm::infinity}}) {
    const control::NonlinearPart psi = psi_part(kernel, p);
    const std::string model = path("scipy_" + std::string(svr::to_string(kernel)) + ".mat");
    const sysid::FitReport lf = linear_fit();
    control::write_composite_file(model, linear_part(), &lf, &psi);
    control::CompositeInverse c(linear_part());
    c.set_nonlinear(psi);
    write_rows(path("psi.txt"), psi.predict(a.data()));
    write_rows(path("drive.txt"), c.drive_for(a).data());
    const auto r = test::run_program(std::string(RIGDRIVE_SYSTEM_PYTHON) + " " + RIGDRIVE_TEST_SCRIPTS_DIR +
                                     "/composite_file_check.py " + model + " " + path("response.txt") + " " + path("psi.txt") +
                                     " " + path("drive.txt"));
    EXPECT_EQ(r.status, 0) << r.output;
    EXPECT_NE(r.output.find("scipy ok"), std::string::npos) << r.output;
    ++checked;
  }
  EXPECT_EQ(checked, 3);
}

TEST(CompositeFile, EveryMalformedVariableIsRefusedByName) {
  expect_refused(std::vector<std::uint8_t>(200, 7), "not a MAT file");
  expect_refused(edited([](auto& v) { std::erase_if(v, [](const Variable& x) { return x.name == "psi_bias"; }); }),
                 "model variable 'psi_bias' is missing");
  expect_refused(edited([](auto& v) { find(v, "psi_bias") = Variable::array("psi_bias", {3, 1}, {1, 2, 3}); }),
                 "'psi_bias' has 3 values, expected 2");
  expect_refused(edited([](auto& v) { find(v, "psi_format_version") = Variable::scalar("psi_format_version", 2); }),
                 "'psi_format_version' is 2; this rigdrive reads version 1");
  expect_refused(edited([](auto& v) { find(v, "psi_format") = Variable::text("psi_format", "something.else"); }),
                 "'psi_format' is not 'rigdrive.composite_psi'");
  expect_refused(edited([](auto& v) { find(v, "psi_kernel") = Variable::text("psi_kernel", "sigmoid"); }),
                 "'psi_kernel' is not a kernel: unknown kernel 'sigmoid'");
  expect_refused(edited([](auto& v) { find(v, "psi_window") = Variable::array("psi_window", {1, 3}, {-4, 2, 0}); }),
                 "'psi_window' is not a window");
  expect_refused(edited([](auto& v) { find(v, "psi_lags") = Variable::array("psi_lags", {1, 3}, {-4, -1, 3}); }),
                 "'psi_lags' does not match psi_window");
  expect_refused(edited([](auto& v) { find(v, "psi_loss_norm") = Variable::scalar("psi_loss_norm", 3); }),
                 "'psi_loss_norm' is not a loss norm: unsupported loss norm");
  expect_refused(edited([](auto& v) { find(v, "psi_input_scale").real[4] = 0.0; }), "'psi_input_scale' holds a value <= 0");
  expect_refused(edited([](auto& v) { find(v, "psi_support_vectors").real[17] = std::numeric_limits<double>::quiet_NaN(); }),
                 "'psi_support_vectors' holds a non-finite number");
  expect_refused(edited([](auto& v) {
                   auto& sv = find(v, "psi_support_vectors");
                   sv = Variable::array("psi_support_vectors", {40, 8}, std::vector<double>(320, 0.5));
                 }),
                 "'psi_support_vectors' is 40 x 8, expected S x 9");
  expect_refused(edited([](auto& v) { find(v, "psi_coefficients") = Variable::array("psi_coefficients", {39, 2}, std::vector<double>(78, 0.1)); }),
                 "'psi_coefficients' is 39 x 2, expected 40 x 2");
  expect_refused(edited([](auto& v) { find(v, "psi_target_scale") = Variable::text("psi_target_scale", "1 2"); }),
                 "'psi_target_scale' is not numeric");
  expect_refused(edited([](auto& v) { find(v, "psi_C") = Variable::scalar("psi_C", -1); }), "'psi_C' must be > 0");
  // The linear part's own reader still guards it.
  expect_refused(edited([](auto& v) { std::erase_if(v, [](const Variable& x) { return x.name == "Hinv"; }); }),
                 "model variable 'Hinv' is missing");
}

TEST(CompositeFile, PsiThatDoesNotFitTheLinearPartIsNotWritten) {
  control::NonlinearPart psi = psi_part(svr::KernelType::rbf, svr::LossNorm::two);
  psi.window = {-4, 4, 1};  // 27 inputs, the model has 9
  EXPECT_THROW(control::encode_composite_file(linear_part(), nullptr, &psi, nullptr), std::invalid_argument);
  psi = psi_part(svr::KernelType::rbf, svr::LossNorm::two);
  psi.target_scale = Eigen::Vector3d(1, 1, 1);  // three outputs, the rig two actuators
  EXPECT_THROW(control::encode_composite_file(linear_part(), nullptr, &psi, nullptr), std::invalid_argument);
  psi = psi_part(svr::KernelType::rbf, svr::LossNorm::two);
  psi.model.coefficients(3, 1) = std::numeric_limits<double>::infinity();
  const std::string out = path("never.mat");
  std::filesystem::create_directories(work_dir);
  std::filesystem::remove(out);
  EXPECT_THROW(control::write_composite_file(out, linear_part(), nullptr, &psi), std::invalid_argument);
  EXPECT_FALSE(std::filesystem::exists(out));
}
