// Holds our Welch PSD to scipy.signal.welch, computed independently in Debian's python3.
#include "rigdrive/signal/excitation.hpp"
#include "rigdrive/signal/psd.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <string>

using namespace rigdrive::signal;

TEST(WelchAgainstScipy, SameDensityLineForLine) {
  ExcitationSpec spec;
  spec.channels = 1;
  spec.duration_s = 30.0;
  spec.seed = 3;
  spec.shape = ExcitationShape::FlatAcceleration;
  const TimeHistory th = generate_excitation(spec);
  const std::string dir = ::testing::TempDir();
  const std::string in = dir + "/welch_in.f64", out = dir + "/welch_out.f64";
  {
    std::ofstream f(in, std::ios::binary);
    f.write(reinterpret_cast<const char*>(th.channel(0).data()), static_cast<std::streamsize>(th.samples() * 8));
  }
  const std::string cmd = std::string(RIGDRIVE_SYSTEM_PYTHON) + " " + RIGDRIVE_TEST_SCRIPTS_DIR +
                          "/welch_reference.py " + in + " " + out + " 204.8 512 256";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << "scipy reference failed: " << cmd;
  const Spectrum ours = welch_psd(th, {.segment_length = 512, .overlap = 0.5, .window = WindowKind::Hann});
  const Eigen::Index lines = ours.frequency_hz.size();
  Eigen::VectorXd ref(2 * lines);
  std::ifstream f(out, std::ios::binary);
  f.read(reinterpret_cast<char*>(ref.data()), static_cast<std::streamsize>(ref.size() * 8));
  ASSERT_TRUE(f.good()) << "scipy wrote fewer lines than expected";
  EXPECT_LT((ours.frequency_hz - ref.head(lines)).cwiseAbs().maxCoeff(), 1e-9);
  const Eigen::VectorXd theirs = ref.tail(lines);
  EXPECT_LT((ours.psd.col(0) - theirs).norm() / theirs.norm(), 1e-10);
}
