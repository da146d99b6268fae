#pragma once
// Known forward models and targets for the limits tests, and the bridge to the numpy/scipy
// reference (dense_drive_reference.py).

#include "rigdrive/limits/actuator_limits.hpp"
#include "rigdrive/limits/forward_model.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace rigdrive::limits::testing {

// An m x n rig of damped resonances: path (j, c) rings at its own frequency and decays within
// the K + 1 taps, with a cross-coupling a third of the direct path's.
inline ForwardModel resonant_rig(Eigen::Index m, Eigen::Index n, int max_lag, double fs = 204.8) {
  std::vector<Eigen::MatrixXd> taps(static_cast<std::size_t>(max_lag) + 1, Eigen::MatrixXd::Zero(m, n));
  for (Eigen::Index j = 0; j < m; ++j) {
    for (Eigen::Index c = 0; c < n; ++c) {
      const double f = 4.0 + 3.0 * static_cast<double>(j) + 1.5 * static_cast<double>(c);  // Hz
      const double gain = (j % n == c ? 1.0 : 0.33) * (1.0 + 0.1 * static_cast<double>(j));
      const double decay = 5.0 / static_cast<double>(max_lag + 1);
      for (int i = 1; i <= max_lag; ++i) {
        taps[static_cast<std::size_t>(i)](j, c) =
            gain * std::exp(-decay * i) * std::sin(2.0 * std::numbers::pi * f * i / fs) * 10.0;
      }
      taps[0](j, c) = j % n == c ? 0.5 : 0.0;  // some feed-through keeps the inverse well posed
    }
  }
  ForwardModel model(std::move(taps), fs);
  model.set_channels(signal::numbered_channels(n, "m", "ACT"), signal::numbered_channels(m, "m/s^2", "SPINDLE"));
  return model;
}

// Smooth random drive (sum of a few sines per channel), then the model's response to it.
inline signal::TimeHistory smooth_drive(Eigen::Index samples, Eigen::Index n, double fs, double amplitude,
                                        unsigned seed) {
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> freq(0.3, 6.0), phase(0.0, 2.0 * std::numbers::pi);
  Eigen::MatrixXd x = Eigen::MatrixXd::Zero(samples, n);
  for (Eigen::Index c = 0; c < n; ++c) {
    for (int s = 0; s < 4; ++s) {
      const double f = freq(gen), ph = phase(gen);
      for (Eigen::Index k = 0; k < samples; ++k) {
        x(k, c) += amplitude / 4.0 * std::sin(2.0 * std::numbers::pi * f * static_cast<double>(k) / fs + ph);
      }
    }
    // Start from rest, as every rig run does.
    for (Eigen::Index k = 0; k < std::min<Eigen::Index>(samples, 40); ++k) {
      x(k, c) *= 0.5 - 0.5 * std::cos(std::numbers::pi * static_cast<double>(k) / 40.0);
    }
  }
  return signal::TimeHistory(signal::numbered_channels(n, "m", "ACT"), fs, x);
}

inline ActuatorLimits actuator(double stroke, double velocity, double acceleration, const std::string& name = "") {
  ActuatorLimits a;
  a.name = name;
  a.stroke_min_m = -stroke;
  a.stroke_max_m = stroke;
  a.max_velocity_m_s = velocity;
  a.max_acceleration_m_s2 = acceleration;
  return a;
}

struct Reference {
  Eigen::MatrixXd drive;  // samples x n
  double objective = 0.0;
};

// Runs dense_drive_reference.py; `limits` empty: unconstrained.
inline Reference python_reference(const std::string& label, const ForwardModel& model,
                                  const signal::TimeHistory& target, double lambda, int order,
                                  const std::vector<ActuatorLimits>& limits = {}) {
  const auto dir = std::filesystem::path(::testing::TempDir()) / ("rigdrive_limits_" + label);
  std::filesystem::create_directories(dir);
  const auto in = dir / "in.txt", out = dir / "out.txt";
  const Eigen::Index L = target.samples(), n = model.drives(), m = model.responses();
  {
    std::ofstream f(in);
    f.precision(17);
    f << L << " " << n << " " << m << " " << model.max_lag() << " " << model.sample_rate() << " " << lambda << " "
      << order << " " << (limits.empty() ? 0 : 1) << "\n";
    for (int i = 0; i <= model.max_lag(); ++i) {
      for (Eigen::Index j = 0; j < m; ++j) {
        for (Eigen::Index c = 0; c < n; ++c) f << model.tap(i)(j, c) << " ";
        f << "\n";
      }
    }
    for (Eigen::Index k = 0; k < L; ++k) {
      for (Eigen::Index j = 0; j < m; ++j) f << target(k, j) << " ";
      f << "\n";
    }
    for (const ActuatorLimits& a : limits) {
      f << a.stroke_min_m << " " << a.stroke_max_m << " " << a.max_velocity_m_s << " " << a.max_acceleration_m_s2 << "\n";
    }
  }
  const std::string cmd = std::string(RIGDRIVE_SYSTEM_PYTHON) + " " + RIGDRIVE_TEST_SCRIPTS_DIR +
                          "/dense_drive_reference.py " + in.string() + " " + out.string();
  if (std::system(cmd.c_str()) != 0) throw std::runtime_error("reference failed: " + cmd);
  Reference r;
  r.drive.resize(L, n);
  std::ifstream f(out);
  for (Eigen::Index k = 0; k < L; ++k) {
    for (Eigen::Index c = 0; c < n; ++c) f >> r.drive(k, c);
  }
  f >> r.objective;
  if (!f) throw std::runtime_error("reference output short: " + out.string());
  return r;
}

inline double rel_err(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) { return (a - b).norm() / b.norm(); }

}  // namespace rigdrive::limits::testing
