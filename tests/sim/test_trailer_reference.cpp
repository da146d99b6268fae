// The linear trailer against an independent model: tests/sim/trailer_linear_reference.py builds
// it in matrix form and discretizes it exactly with scipy (Debian's python3-scipy), so this
// checks the C++ physics, the RK4 sub-stepping and the sampling order together.

#include "rigdrive/sim/trailer.hpp"

#include "drive_helpers.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <unistd.h>

using namespace rigdrive;
using namespace rigdrive::sim;

TEST(TrailerReference, LinearModelMatchesScipyExactDiscretization) {
  TrailerParams p;
  p.linear = true;
  TrailerAxle plant{p};
  const auto drive = test::noise_drive(2, p.sample_rate_hz, 1024, 0.01, 20, 7);
  const auto y = simulate(plant, drive);

  const std::string dir = ::testing::TempDir();
  const std::string in = dir + "/trailer_drive_" + std::to_string(getpid()) + ".csv";
  const std::string out = dir + "/trailer_ref_" + std::to_string(getpid()) + ".csv";
  {
    std::ofstream f(in);
    f.precision(17);
    for (Eigen::Index t = 0; t < drive.samples(); ++t) f << drive(t, 0) << "," << drive(t, 1) << "\n";
  }
  std::ostringstream cmd;
  cmd.precision(17);
  cmd << RIGDRIVE_SYSTEM_PYTHON << " " << RIGDRIVE_TEST_SCRIPTS_DIR << "/trailer_linear_reference.py " << in
      << " " << out << " rate=" << p.sample_rate_hz << " bandwidth_hz=" << p.servo.bandwidth_hz
      << " body_mass=" << p.body_mass << " body_roll_inertia=" << p.body_roll_inertia
      << " axle_mass=" << p.axle_mass << " axle_roll_inertia=" << p.axle_roll_inertia
      << " spring_track=" << p.spring_track << " track=" << p.track << " k_susp=" << p.suspension.stiffness
      << " c_comp=" << p.suspension.damping_compression << " c_reb=" << p.suspension.damping_rebound
      << " k_tire=" << p.tire.stiffness << " c_tire=" << p.tire.damping;
  ASSERT_EQ(std::system(cmd.str().c_str()), 0) << cmd.str();
  std::ifstream f(out);
  ASSERT_TRUE(f) << out;
  Eigen::MatrixXd ref(drive.samples(), 2);
  std::string line;
  for (Eigen::Index t = 0; t < drive.samples(); ++t) {
    ASSERT_TRUE(std::getline(f, line)) << "reference ended at sample " << t;
    std::istringstream ls(line);
    char comma = 0;
    ls >> ref(t, 0) >> comma >> ref(t, 1);
  }
  std::remove(in.c_str());
  std::remove(out.c_str());
  const double scale = ref.cwiseAbs().maxCoeff();
  ASSERT_GT(scale, 1.0);
  // RK4 with 10 substeps against the exact discretization: agreement to a few parts per million.
  EXPECT_LT((y.data() - ref).cwiseAbs().maxCoeff(), 1e-5 * scale);
}
