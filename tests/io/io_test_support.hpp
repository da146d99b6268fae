#pragma once
// Helpers shared by the io tests: a scratch directory per test, and test signals.

#include "rigdrive/signal/time_history.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <unistd.h>

namespace rigdrive::io::test {

// A fresh directory under the system temp dir, removed when the test ends.
class ScratchDir {
 public:
  ScratchDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name = std::string("rigdrive-io-") + (info ? info->test_suite_name() : "x") + "-" +
                       (info ? info->name() : "y") + "-" + std::to_string(::getpid());
    for (char& c : name) {
      if (c == '/') c = '_';
    }
    path_ = std::filesystem::temp_directory_path() / name;
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~ScratchDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  std::string file(const std::string& name) const { return (path_ / name).string(); }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

// Channels of different character: a sine, a ramp with offset, a constant, a chirp, ...
inline signal::TimeHistory test_history(Eigen::Index channels, Eigen::Index samples, double rate = 204.8) {
  std::vector<signal::ChannelInfo> infos;
  Eigen::MatrixXd data(samples, channels);
  for (Eigen::Index c = 0; c < channels; ++c) {
    infos.push_back({"CH_" + std::to_string(c + 1), c % 2 == 0 ? "m" : "m/s^2"});
    for (Eigen::Index i = 0; i < samples; ++i) {
      const double t = static_cast<double>(i) / rate;
      switch (c % 4) {
        case 0: data(i, c) = 0.025 * std::sin(2.0 * M_PI * 1.7 * t); break;
        case 1: data(i, c) = 9.81 + 3.0 * std::cos(2.0 * M_PI * 11.0 * t) - 0.01 * t; break;
        case 2: data(i, c) = -1234.5 + 0.5 * static_cast<double>(i % 17); break;
        default: data(i, c) = 1e-4 * std::sin(2.0 * M_PI * (0.5 + 2.0 * t) * t); break;
      }
    }
  }
  return signal::TimeHistory(std::move(infos), rate, std::move(data));
}

}  // namespace rigdrive::io::test
