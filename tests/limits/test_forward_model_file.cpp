// The forward model file: every field round-trips exactly, scipy.io.loadmat (no rigdrive code)
// finds the same taps and applies them as the file says, and neither model file is ever taken
// for the other.

#include "limits_test_support.hpp"

#include "rigdrive/limits/forward_model_file.hpp"
#include "rigdrive/sysid/mat5.hpp"
#include "rigdrive/sysid/model_file.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

using namespace rigdrive;
using namespace rigdrive::limits;
using namespace rigdrive::limits::testing;

namespace {

std::filesystem::path temp_dir() {
  auto dir = std::filesystem::path(::testing::TempDir()) / "rigdrive_forward_model";
  std::filesystem::create_directories(dir);
  return dir;
}

sysid::FitReport sample_fit() {
  sysid::FitReport fit;
  fit.regularizer = "ridge";
  fit.gamma = 0.0125;
  fit.gamma_from_gcv = true;
  fit.train_samples = 4000;
  fit.holdout_samples = 1000;
  fit.train_error_ratio = Eigen::Vector3d(0.01, 0.02, 0.03);
  fit.holdout_error_ratio = Eigen::Vector3d(0.04, 0.05, 0.06);
  return fit;
}

template <class F>
std::string message_of(F&& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "(no exception)";
}

}  // namespace

TEST(ForwardModelFile, RoundTripsEveryFieldExactly) {
  const ForwardModel model = resonant_rig(3, 2, 17);
  const sysid::FitReport fit = sample_fit();
  const auto path = (temp_dir() / "roundtrip.mat").string();
  write_forward_model_file(path, model, &fit);
  const ForwardModelFile back = read_forward_model_file(path);
  ASSERT_EQ(back.model.max_lag(), 17);
  ASSERT_EQ(back.model.responses(), 3);
  ASSERT_EQ(back.model.drives(), 2);
  for (int i = 0; i <= 17; ++i) EXPECT_EQ(back.model.tap(i), model.tap(i)) << "lag " << i;
  EXPECT_EQ(back.model.sample_rate(), model.sample_rate());
  ASSERT_EQ(back.model.drive_channels().size(), 2u);
  ASSERT_EQ(back.model.response_channels().size(), 3u);
  for (std::size_t c = 0; c < 2; ++c) {
    EXPECT_EQ(back.model.drive_channels()[c].name, model.drive_channels()[c].name);
    EXPECT_EQ(back.model.drive_channels()[c].unit, model.drive_channels()[c].unit);
  }
  for (std::size_t j = 0; j < 3; ++j) {
    EXPECT_EQ(back.model.response_channels()[j].name, model.response_channels()[j].name);
    EXPECT_EQ(back.model.response_channels()[j].unit, model.response_channels()[j].unit);
  }
  EXPECT_EQ(back.format_version, 1);
  EXPECT_EQ(back.fit.regularizer, fit.regularizer);
  EXPECT_EQ(back.fit.gamma, fit.gamma);
  EXPECT_TRUE(back.fit.gamma_from_gcv);
  EXPECT_EQ(back.fit.train_samples, fit.train_samples);
  EXPECT_EQ(back.fit.holdout_samples, fit.holdout_samples);
  EXPECT_EQ(back.fit.train_error_ratio, fit.train_error_ratio);
  EXPECT_EQ(back.fit.holdout_error_ratio, fit.holdout_error_ratio);
  EXPECT_NE(back.created_by.find("rigdrive"), std::string::npos);
  // The same model: the same response, bit for bit.
  const signal::TimeHistory drive = smooth_drive(300, 2, 204.8, 0.01, 3);
  EXPECT_EQ(back.model.apply(drive).data(), model.apply(drive).data());
}

TEST(ForwardModelFile, WithoutAFitTheFitFieldsStayEmpty) {
  const auto path = (temp_dir() / "nofit.mat").string();
  write_forward_model_file(path, resonant_rig(1, 1, 3));
  const ForwardModelFile back = read_forward_model_file(path);
  EXPECT_EQ(back.fit.train_samples, 0);
  EXPECT_EQ(back.fit.holdout_error_ratio.size(), 0);
  EXPECT_EQ(back.model.tap(3), resonant_rig(1, 1, 3).tap(3));
}

TEST(ForwardModelFile, ScipyReadsTheTapsAndAppliesThemAsDocumented) {
  const ForwardModel model = resonant_rig(3, 2, 9);
  const auto dir = temp_dir();
  const auto mat = (dir / "scipy.mat").string(), txt = (dir / "scipy_taps.txt").string();
  write_forward_model_file(mat, model, nullptr);
  {
    std::ofstream f(txt);
    f.precision(17);
    f << model.responses() << " " << model.drives() << " " << model.max_lag() << " " << model.sample_rate() << "\n";
    for (int i = 0; i <= model.max_lag(); ++i) {
      for (Eigen::Index j = 0; j < model.responses(); ++j) {
        for (Eigen::Index c = 0; c < model.drives(); ++c) f << model.tap(i)(j, c) << " ";
      }
      f << "\n";
    }
  }
  const signal::TimeHistory drive = smooth_drive(200, 2, 204.8, 0.01, 11);
  const Eigen::MatrixXd response = model.apply(drive.data());
  {
    std::ofstream in(txt + ".in"), out(txt + ".out");
    in.precision(17);
    out.precision(17);
    in << drive.data() << "\n";
    out << response << "\n";
  }
  const std::string cmd = std::string(RIGDRIVE_SYSTEM_PYTHON) + " " + RIGDRIVE_TEST_SCRIPTS_DIR +
                          "/check_forward_model.py " + mat + " " + txt;
  EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
}

TEST(ForwardModelFile, AnInverseModelFileIsRefusedAndSaysWhatItIs) {
  std::vector<Eigen::MatrixXd> taps(5, Eigen::MatrixXd::Identity(2, 2));
  const auto inverse = (temp_dir() / "hinv.mat").string();
  sysid::write_model_file(inverse, sysid::InverseFir(-2, taps, 204.8));
  const std::string why = message_of([&] { read_forward_model_file(inverse); });
  EXPECT_NE(why.find("hinv.mat"), std::string::npos) << why;
  EXPECT_NE(why.find("inverse model"), std::string::npos) << why;
  EXPECT_NE(why.find("rigdrive drive identify"), std::string::npos) << why;
  // And the other way round: sysid's reader does not take a forward model for an inverse.
  const auto forward = (temp_dir() / "forward_for_sysid.mat").string();
  write_forward_model_file(forward, resonant_rig(2, 2, 4));
  const std::string other = message_of([&] { sysid::read_model_file(forward); });
  EXPECT_NE(other.find("rigdrive_format"), std::string::npos) << other;
}

TEST(ForwardModelFile, ForeignAndDamagedFilesAreNamed) {
  const auto dir = temp_dir();
  // Not a MAT file at all.
  const auto text = (dir / "notes.mat").string();
  std::ofstream(text) << "these are not taps\n";
  EXPECT_NE(message_of([&] { read_forward_model_file(text); }).find("notes.mat"), std::string::npos);
  // A MAT file without the marker (someone's own MATLAB export).
  using sysid::mat5::Variable;
  const auto foreign = sysid::mat5::encode({Variable::scalar("H", 1.0)}, "exported by hand");
  const std::string no_marker = message_of([&] { decode_forward_model_file(foreign, "export.mat"); });
  EXPECT_NE(no_marker.find("not a rigdrive model file"), std::string::npos) << no_marker;
  // A newer version than this reader knows.
  auto vars = sysid::mat5::decode(encode_forward_model_file(resonant_rig(1, 1, 2), nullptr), "x");
  for (auto& v : vars) {
    if (v.name == "format_version") v.real[0] = 2;
  }
  const std::string version = message_of([&] { decode_forward_model_file(sysid::mat5::encode(vars, "v2"), "v2.mat"); });
  EXPECT_NE(version.find("format_version"), std::string::npos) << version;
  EXPECT_NE(version.find("version 1"), std::string::npos) << version;
  // A NaN tap.
  vars = sysid::mat5::decode(encode_forward_model_file(resonant_rig(1, 1, 2), nullptr), "x");
  for (auto& v : vars) {
    if (v.name == "H") v.real[1] = std::nan("");
  }
  const std::string nan = message_of([&] { decode_forward_model_file(sysid::mat5::encode(vars, "nan"), "nan.mat"); });
  EXPECT_NE(nan.find("non-finite tap"), std::string::npos) << nan;
  EXPECT_NE(nan.find("lag 1"), std::string::npos) << nan;
  // max_lag that disagrees with H.
  vars = sysid::mat5::decode(encode_forward_model_file(resonant_rig(1, 1, 2), nullptr), "x");
  for (auto& v : vars) {
    if (v.name == "max_lag") v.real[0] = 5;
  }
  EXPECT_NE(message_of([&] { decode_forward_model_file(sysid::mat5::encode(vars, "k"), "k.mat"); }).find("max_lag"),
            std::string::npos);
  // A missing file.
  EXPECT_NE(message_of([&] { read_forward_model_file((dir / "absent.mat").string()); }).find("absent.mat"), std::string::npos);
}
