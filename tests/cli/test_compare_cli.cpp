// `rigdrive compare` on records whose answers are known in closed form: the achieved file is the
// desired one sampled at twice the rate, 0.25 s late, its channels in the other order, one of
// them 10 % too large. Sums of sines periodic in the record make the resampling exact, so the
// scaled channel's damage ratio must be 1.1^b, its m 0.1, and the other channel must match.

#include "rigdrive/io/csv.hpp"
#include "rigdrive/io/rpc3.hpp"
#include "rigdrive/signal/time_history.hpp"

#include "run_program.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

namespace {

rigdrive::test::ProgramRun compare(const std::string& args) {
  return rigdrive::test::run_program(std::string(RIGDRIVE_BINARY_DIR) + "/bin/rigdrive compare " + args);
}

// A road-like load: sines at whole multiples of 1/20 Hz, periodic in a 20 s record.
double load(int channel, double t) {
  double x = 0.0;
  for (int k = 1; k <= 12; ++k) {
    const double f = (3.0 * k + channel) / 20.0;
    x += std::sin(2.0 * std::numbers::pi * f * t + 0.7 * k * (channel + 1)) / k;
  }
  return x;
}

rigdrive::signal::TimeHistory record(double rate, double delay_s, bool swapped, double gain_first) {
  using rigdrive::signal::ChannelInfo;
  const auto samples = static_cast<Eigen::Index>(std::llround(20.0 * rate));
  std::vector<ChannelInfo> ch = {{"LEFT_Z", "m"}, {"RIGHT_Z", "m"}};
  if (swapped) std::swap(ch[0], ch[1]);
  rigdrive::signal::TimeHistory th(ch, rate, samples);
  for (Eigen::Index k = 0; k < samples; ++k) {
    const double t = static_cast<double>(k) / rate - delay_s;
    const double left = gain_first * load(0, t), right = load(1, t);
    th(k, swapped ? 1 : 0) = left;
    th(k, swapped ? 0 : 1) = right;
  }
  return th;
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  for (std::string item; std::getline(ss, item, ',');) out.push_back(item);
  return out;
}

const std::string dir = ::testing::TempDir();

}  // namespace

TEST(CliCompare, KnownScaleShiftAndRateInClosedForm) {
  const std::string desired = dir + "/cmp_desired.rsp", achieved = dir + "/cmp_achieved.csv";
  rigdrive::io::Rpc3WriteOptions wo;
  wo.floating_point = true;
  rigdrive::io::write_rpc3(desired, record(100.0, 0.0, false, 1.0), wo);
  rigdrive::io::write_csv(achieved, record(200.0, 0.25, true, 1.1));

  auto r = compare(desired + " " + achieved);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("resampled to 100 Hz"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("matched by name"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("+25 samples (+0.25 s)"), std::string::npos) << r.output;

  r = compare(desired + " " + achieved + " --csv --b 3,5,8");
  ASSERT_EQ(r.status, 0) << r.output;
  std::stringstream lines(r.output);
  std::string header, left, right;
  std::getline(lines, header);
  std::getline(lines, left);
  std::getline(lines, right);
  const auto h = split(header), l = split(left), g = split(right);
  ASSERT_EQ(h.size(), 16u) << header;
  ASSERT_EQ(l.size(), h.size()) << left;
  ASSERT_EQ(g.size(), h.size()) << right;
  auto col = [&](const std::vector<std::string>& row, const std::string& name) -> double {
    for (std::size_t i = 0; i < h.size(); ++i) {
      if (h[i] == name) return std::stod(row[i]);
    }
    ADD_FAILURE() << "no column " << name << " in " << header;
    return NAN;
  };
  EXPECT_EQ(l[0], "LEFT_Z");
  EXPECT_EQ(col(l, "lag_samples"), 25);
  // float32 storage of the desired file limits agreement to about 1e-6 relative.
  const double tol = 1e-4;
  EXPECT_NEAR(col(l, "rms_ratio"), 1.1, tol);
  EXPECT_NEAR(col(l, "m"), 0.1, tol);
  EXPECT_NEAR(col(l, "max_ratio"), 1.1, tol);
  EXPECT_NEAR(col(l, "min_ratio"), 1.1, tol);
  EXPECT_NEAR(col(l, "correlation"), 1.0, tol);
  EXPECT_NEAR(col(l, "damage_ratio_b3"), std::pow(1.1, 3), 1e-3);
  EXPECT_NEAR(col(l, "damage_ratio_b5"), std::pow(1.1, 5), 1e-3);
  EXPECT_NEAR(col(l, "damage_ratio_b8"), std::pow(1.1, 8), 1e-3);
  EXPECT_EQ(g[0], "RIGHT_Z");
  EXPECT_NEAR(col(g, "m"), 0.0, tol);
  EXPECT_NEAR(col(g, "damage_ratio_b5"), 1.0, 1e-3);
  EXPECT_EQ(col(g, "mean_crossings_desired"), col(g, "mean_crossings_achieved"));
  EXPECT_GE(col(g, "mean_crossings_desired"), 3);

  // Without the lag search the shift shows as error.
  r = compare(desired + " " + achieved + " --csv --max-lag 0");
  ASSERT_EQ(r.status, 0) << r.output;
  std::stringstream l2(r.output);
  std::getline(l2, header);
  std::getline(l2, left);
  EXPECT_GT(col(split(left), "m"), 0.5);

  r = compare(desired + " " + achieved + " --crossings --levels 5");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("level crossings of RIGHT_Z"), std::string::npos) << r.output;
}

TEST(CliCompare, BadInputSaysWhatIsWrong) {
  const std::string desired = dir + "/cmp_bad_desired.csv", other = dir + "/cmp_bad_other.csv";
  rigdrive::io::write_csv(desired, record(100.0, 0.0, false, 1.0));
  rigdrive::signal::TimeHistory three(rigdrive::signal::numbered_channels(3, "m"), 100.0, 500);
  rigdrive::io::write_csv(other, three);
  auto r = compare(desired + " " + other);
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("lacks desired channel(s) LEFT_Z, RIGHT_Z"), std::string::npos) << r.output;
  r = compare(desired + " " + desired + " --b 3,x");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("'x' is not a positive number"), std::string::npos) << r.output;
  r = compare(desired + " " + desired + " --residue full");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("--residue must be half or repeated"), std::string::npos) << r.output;
  r = compare(desired + " " + dir + "/cmp_missing.rsp");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("cmp_missing.rsp"), std::string::npos) << r.output;
  // A record against itself: every ratio 1, m 0.
  r = compare(desired + " " + desired + " --csv");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("LEFT_Z,m,0,0,"), std::string::npos) << r.output;
}
