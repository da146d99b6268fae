// Ordinary and multiple coherence of a noise run, held to scipy.signal.coherence and to the
// multiple coherence numpy computes from scipy.signal.csd, and the low-coherence bands found
// where a response was drowned in noise on purpose.

#include "plants.hpp"

#include "rigdrive/sysid/coherence.hpp"
#include "rigdrive/sysid/frf.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <string>

using namespace rigdrive;
using namespace rigdrive::sysid;
using namespace rigdrive::sysid::testing;

namespace {
void write_rows(const std::string& path, const Eigen::MatrixXd& x) {
  const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> rows = x;
  std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(rows.data()), rows.size() * 8);
}

// Two drives, two responses through a mixing plant, with measurement noise on the responses:
// response 2's noise is band-passed to 30-40 Hz (of 100 Hz), where its coherence collapses.
struct NoisyRun {
  Eigen::MatrixXd drive, response;
};
NoisyRun noisy_run() {
  const Eigen::Matrix2d mixing = (Eigen::Matrix2d() << 1.0, 0.3, -0.2, 0.8).finished();
  const auto plant = diagonal_plant({1.0, -0.6, 0.2}, {1.0, 0.5}, mixing);
  NoisyRun r;
  r.drive = white_noise(30000, 2, 61);
  r.response = run_plant(plant, r.drive);
  r.response.col(0) += 0.3 * white_noise(30000, 1, 62);
  const Eigen::MatrixXd n = white_noise(30000, 1, 63, 8.0);
  r.response.col(1) += low_pass(n, 0.4) - low_pass(n, 0.3);
  return r;
}
}  // namespace

TEST(Coherence, OrdinaryAndMultipleAgreeWithScipy) {
  const NoisyRun run = noisy_run();
  FrfOptions o;
  o.segment_length = 256;
  const FrfEstimate frf = estimate_h1(history(run.drive), history(run.response), o);
  const std::string dir = ::testing::TempDir();
  const std::string dfile = dir + "/coh_drive.f64", rfile = dir + "/coh_resp.f64", out = dir + "/coh_out.f64";
  write_rows(dfile, run.drive);
  write_rows(rfile, run.response);
  const std::string cmd = std::string(RIGDRIVE_SYSTEM_PYTHON) + " " + RIGDRIVE_TEST_SCRIPTS_DIR +
                          "/coherence_reference.py " + dfile + " 2 " + rfile + " 2 100 256 128 " + out;
  ASSERT_EQ(std::system(cmd.c_str()), 0) << "scipy reference failed: " << cmd;
  const Eigen::Index lines = frf.frequency_hz.size();
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> ref(lines, 6);
  std::ifstream f(out, std::ios::binary);
  f.read(reinterpret_cast<char*>(ref.data()), ref.size() * 8);
  ASSERT_TRUE(f.good()) << "scipy wrote fewer lines than expected";
  ASSERT_EQ(frf.ordinary_coherence.size(), 2u);
  for (Eigen::Index j = 0; j < 2; ++j) {
    for (Eigen::Index c = 0; c < 2; ++c) {
      const Eigen::VectorXd theirs = ref.col(2 * j + c);
      EXPECT_LT((frf.ordinary_coherence[static_cast<std::size_t>(j)].col(c) - theirs).cwiseAbs().maxCoeff(), 1e-9)
          << "response " << j << " drive " << c;
    }
    const Eigen::VectorXd theirs = ref.col(4 + j);
    // Skip DC and Nyquist: the Hann window's DC line is tiny and scipy leaves its imaginary noise.
    EXPECT_LT((frf.coherence.col(j).segment(1, lines - 2) - theirs.segment(1, lines - 2)).cwiseAbs().maxCoeff(), 1e-8)
        << "multiple coherence of response " << j;
  }
  // The ordinary coherences of a response with independent drives add up to its multiple one.
  const Eigen::VectorXd sum = frf.ordinary_coherence[0].rowwise().sum();
  EXPECT_LT((sum - frf.coherence.col(0)).segment(1, lines - 2).cwiseAbs().maxCoeff(), 0.1);
}

TEST(Coherence, LowBandsAreWhereTheNoiseWas) {
  const NoisyRun run = noisy_run();
  FrfOptions o;
  o.segment_length = 256;
  const FrfEstimate frf = estimate_h1(history(run.drive), history(run.response), o);
  const auto bands = low_coherence_bands(frf, 0.5, 1.0, 49.0);
  ASSERT_FALSE(bands.empty());
  for (const auto& b : bands) {
    EXPECT_EQ(b.response, 1) << b.f_low_hz << "-" << b.f_high_hz << " Hz";
    EXPECT_LT(b.minimum, 0.5);
  }
  // One band, about 30-40 Hz (the band-pass edges are soft).
  ASSERT_EQ(bands.size(), 1u);
  EXPECT_NEAR(bands[0].f_low_hz, 30.0, 4.0);
  EXPECT_NEAR(bands[0].f_high_hz, 40.0, 4.0);
  EXPECT_TRUE(low_coherence_bands(frf, 0.5, 1.0, 20.0).empty());
  EXPECT_THROW(low_coherence_bands(frf, 0.0, 1.0, 20.0), std::invalid_argument);
  EXPECT_THROW(low_coherence_bands(frf, 0.5, 20.0, 1.0), std::invalid_argument);
}
