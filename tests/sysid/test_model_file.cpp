// The model file round-trips, and scipy.io.loadmat (no rigdrive code) finds the same taps.

#include "plants.hpp"

#include "rigdrive/sysid/mat5.hpp"
#include "rigdrive/sysid/model_file.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

using namespace rigdrive;
using namespace rigdrive::sysid;
using namespace rigdrive::sysid::testing;

namespace {

InverseFir sample_model() {
  std::vector<Eigen::MatrixXd> taps;
  for (int k = -3; k <= 4; ++k) taps.push_back(white_noise(2, 3, 200u + static_cast<unsigned>(k + 5)));
  InverseFir model(-3, taps, 204.8);
  model.drive_channels() = signal::numbered_channels(2, "mm", "DRV");
  model.response_channels() = signal::numbered_channels(3, "m/s^2", "ACC");
  model.drive_scale() = Eigen::Vector2d(1.5, 2.5);
  model.response_scale() = Eigen::Vector3d(0.1, 0.2, 0.3);
  return model;
}

std::filesystem::path temp_dir() {
  auto dir = std::filesystem::path(::testing::TempDir()) / "rigdrive_sysid_model";
  std::filesystem::create_directories(dir);
  return dir;
}

}  // namespace

TEST(ModelFile, RoundTripsEveryField) {
  const InverseFir model = sample_model();
  FitReport fit;
  fit.regularizer = "decay (mu=0.1, k_s=400 -> k_c=173.7)";
  fit.gamma = 2.5;
  fit.gamma_from_gcv = true;
  fit.train_samples = 1000;
  fit.holdout_samples = 250;
  fit.train_mse = Eigen::Vector2d(0.1, 0.2);
  fit.holdout_mse = Eigen::Vector2d(0.3, 0.4);
  const auto path = (temp_dir() / "roundtrip.mat").string();
  write_model_file(path, model, &fit);
  const ModelFile back = read_model_file(path);
  ASSERT_EQ(back.model.kmin(), -3);
  ASSERT_EQ(back.model.kmax(), 4);
  for (int k = -3; k <= 4; ++k) EXPECT_EQ(back.model.tap(k), model.tap(k)) << k;
  EXPECT_EQ(back.model.sample_rate(), 204.8);
  EXPECT_EQ(back.model.drive_channels()[1].name, "DRV2");
  EXPECT_EQ(back.model.drive_channels()[1].unit, "mm");
  EXPECT_EQ(back.model.response_channels()[2].unit, "m/s^2");
  EXPECT_EQ(back.model.response_scale(), model.response_scale());
  EXPECT_EQ(back.regularizer, fit.regularizer);
  EXPECT_EQ(back.gamma, 2.5);
  EXPECT_TRUE(back.gamma_from_gcv);
  EXPECT_EQ(back.holdout_samples, 250);
  EXPECT_EQ(back.holdout_mse, fit.holdout_mse);
}

TEST(ModelFile, ScipyLoadmatFindsTheSameTaps) {
  const InverseFir model = sample_model();
  const auto dir = temp_dir();
  const auto path = (dir / "scipy.mat").string(), taps = (dir / "taps.txt").string();
  write_model_file(path, model, nullptr);
  {
    std::ofstream f(taps);
    f.precision(17);
    f << "2 3 -3 4 204.8\n";
    for (int k = -3; k <= 4; ++k) {
      for (Eigen::Index c = 0; c < 2; ++c) {
        for (Eigen::Index j = 0; j < 3; ++j) f << model.tap(k)(c, j) << " ";
      }
      f << "\n";
    }
    const Eigen::MatrixXd a = white_noise(60, 3, 9);
    const Eigen::MatrixXd c = model.apply(a);
    std::ofstream fin(taps + ".in"), fout(taps + ".out");
    fin.precision(17);
    fout.precision(17);
    fin << a << "\n";
    fout << c << "\n";
  }
  const std::string cmd = std::string(RIGDRIVE_SYSTEM_PYTHON) + " " + RIGDRIVE_TEST_SCRIPTS_DIR +
                          "/check_model_file.py " + path + " " + taps;
  EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
}

TEST(ModelFile, RefusesWhatItCannotRead) {
  const InverseFir model = sample_model();
  std::vector<std::uint8_t> bytes = encode_model_file(model, nullptr);
  EXPECT_NO_THROW(decode_model_file(bytes, "good"));
  // Truncated anywhere: an error naming the file, never a crash.
  for (std::size_t cut : {std::size_t{0}, std::size_t{100}, std::size_t{131}, bytes.size() / 2, bytes.size() - 3}) {
    std::vector<std::uint8_t> part(bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(cut));
    try {
      decode_model_file(part, "cut.mat");
      ADD_FAILURE() << "accepted a file cut at " << cut;
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find("cut.mat"), std::string::npos) << e.what();
    }
  }
  // A newer format version is refused by name.
  std::vector<mat5::Variable> vars = mat5::decode(bytes, "good");
  for (auto& v : vars) {
    if (v.name == "format_version") v.real[0] = 2;
  }
  try {
    decode_model_file(mat5::encode(vars, "test"), "v2.mat");
    ADD_FAILURE();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("format_version"), std::string::npos) << e.what();
  }
  EXPECT_THROW(read_model_file((temp_dir() / "does-not-exist.mat").string()), std::exception);
}
