// Every signal routine refuses the lengths it cannot handle with a message, never a crash: a
// 1-sample target reached signal::rfft through band_pass and died with SIGSEGV.
#include "rigdrive/signal/fft.hpp"
#include "rigdrive/signal/filter.hpp"
#include "rigdrive/signal/psd.hpp"

#include <gtest/gtest.h>

#include <functional>
#include <stdexcept>
#include <string>

using namespace rigdrive::signal;

namespace {

std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(ShortRecords, OneSampleIsRefusedEverywhere) {
  const Eigen::VectorXd one = Eigen::VectorXd::Constant(1, 0.3);
  EXPECT_NE(message_of([&] { rfft(one, 1); }).find("at least 2"), std::string::npos);
  EXPECT_NE(message_of([&] { irfft(Eigen::VectorXcd::Zero(1), 1); }).find("at least 2"), std::string::npos);
  EXPECT_NE(message_of([&] { rfft(one, 0); }).find("at least 2"), std::string::npos);
  const std::string bp = message_of([&] { band_pass(Eigen::MatrixXd::Constant(1, 2, 0.3), 204.8, BandPass{0.5, 50.0, 0.5}); });
  EXPECT_NE(bp.find("1 sample"), std::string::npos) << bp;
  const TimeHistory th(numbered_channels(1), 204.8, Eigen::MatrixXd::Constant(1, 1, 0.3));
  EXPECT_FALSE(message_of([&] { resample(th, 409.6); }).empty());
  EXPECT_FALSE(message_of([&] { welch_psd(th, WelchOptions{}); }).empty());
}

TEST(ShortRecords, TwoSamplesAndNoneStillWork) {
  EXPECT_EQ(band_pass(Eigen::MatrixXd(0, 2), 204.8, BandPass{0.5, 50.0, 0.5}).rows(), 0);
  // Two samples: the mirror pad is one sample each side; a band reaching 0 Hz and Nyquist keeps them.
  Eigen::MatrixXd two(2, 1);
  two << 1.0, 3.0;
  const Eigen::MatrixXd out = band_pass(two, 204.8, BandPass{});
  EXPECT_NEAR(out(0, 0), 1.0, 1e-12);
  EXPECT_NEAR(out(1, 0), 3.0, 1e-12);
  const Eigen::VectorXcd s = rfft(Eigen::Vector2d(1.0, 3.0), 2);
  EXPECT_NEAR(s[0].real(), 4.0, 1e-12);  // numpy.fft.rfft([1, 3]) = [4, -2]
  EXPECT_NEAR(s[1].real(), -2.0, 1e-12);
}
