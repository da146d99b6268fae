#pragma once
// Drives and schedules on disk for the schedule tests: a scratch folder per test, the trailer
// rig's two actuators (trailer_rig.hpp), drives as RPC III files.

#include "trailer_rig.hpp"

#include "rigdrive/io/rpc3.hpp"
#include "rigdrive/signal/time_history.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>

namespace rigdrive::test {

class ScheduleDir {
 public:
  ScheduleDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name = std::string("rigdrive-schedule-") + info->test_suite_name() + "-" + info->name() + "-" +
                       std::to_string(::getpid());
    for (char& c : name) {
      if (c == '/') c = '_';
    }
    path_ = std::filesystem::temp_directory_path() / name;
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~ScheduleDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  std::string file(const std::string& name) const { return (path_ / name).string(); }
  std::string write(const std::string& name, const std::string& text) const {
    std::ofstream(file(name)) << text;
    return file(name);
  }
  std::string write_drive(const std::string& name, const signal::TimeHistory& d) const {
    io::Rpc3WriteOptions o;
    o.floating_point = true;
    o.date = "";
    io::write_rpc3(file(name), d, o);
    return file(name);
  }

 private:
  std::filesystem::path path_;
};

// `seconds` of a sine burst of `amplitude_m` at `hz` under a half-sine window (0 at both ends),
// plus `offset_m` everywhere; RIGHT_Z is -0.5 LEFT_Z.
inline signal::TimeHistory burst(double seconds, double amplitude_m, double hz = 2.0, double offset_m = 0.0,
                                 double fs = 204.8) {
  const auto n = static_cast<Eigen::Index>(std::lround(seconds * fs));
  signal::TimeHistory d({{"LEFT_Z", "m"}, {"RIGHT_Z", "m"}}, fs, n);
  for (Eigen::Index k = 0; k < n; ++k) {
    const double w = std::sin(std::numbers::pi * static_cast<double>(k) / static_cast<double>(n - 1));
    const double x = amplitude_m * w * std::sin(2.0 * std::numbers::pi * hz * static_cast<double>(k) / fs);
    d(k, 0) = offset_m + x;
    d(k, 1) = offset_m - 0.5 * x;
  }
  return d;
}

}  // namespace rigdrive::test
