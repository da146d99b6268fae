// The classical H1/pseudo-inverse baseline and the time-domain inverse agree on a linear rig.

#include "plants.hpp"

#include "rigdrive/sysid/frf.hpp"
#include "rigdrive/sysid/identify.hpp"

#include <gtest/gtest.h>

using namespace rigdrive;
using namespace rigdrive::sysid;
using namespace rigdrive::sysid::testing;

TEST(FrfBaseline, AgreesWithTheTimeDomainInverseOnALinearRig) {
  const Eigen::Matrix2d mixing = (Eigen::Matrix2d() << 1.0, 0.3, -0.2, 0.8).finished();
  const auto plant = diagonal_plant({1.0, -0.6, 0.2}, {1.0, 0.5}, mixing);
  const Eigen::MatrixXd drive = white_noise(40000, 2, 51);
  const Eigen::MatrixXd response = run_plant(plant, drive);
  FrfOptions fo;
  fo.segment_length = 512;
  fo.kmin = -64;
  fo.kmax = 63;
  const FrfEstimate frf = estimate_h1(history(drive), history(response), fo);
  EXPECT_GT(frf.segments, 100);
  EXPECT_GT(frf.coherence.minCoeff(), 0.99) << "a noise-free linear rig is fully coherent";
  const InverseFir from_frf = frf_inverse_fir(history(drive), history(response), fo);

  IdentifyOptions io;
  io.kmin = -64;
  io.kmax = 63;
  const InverseFir from_ls = identify_inverse_fir(history(drive), history(response), io).model;

  Eigen::MatrixXd a = low_pass(white_noise(4000, 2, 52), 0.2);
  const Eigen::MatrixXd c_frf = from_frf.apply(a), c_ls = from_ls.apply(a);
  const double diff = (c_frf - c_ls).norm() / c_ls.norm();
  EXPECT_LT(diff, 0.02) << "relative difference of the drives the two models compute";
  // And both drive the rig to the desired response.
  const double err_frf = (run_plant(plant, c_frf) - a).norm() / a.norm();
  EXPECT_LT(err_frf, 0.02);
}

TEST(FrfBaseline, TikhonovAndBadInput) {
  const Eigen::MatrixXd d = white_noise(5000, 2, 61);
  Eigen::MatrixXd r = d;
  r.col(1) = d.col(0);  // rank one: the second drive is invisible, a pseudo-inverse is needed
  FrfOptions fo;
  fo.segment_length = 256;
  fo.kmin = -10;
  fo.kmax = 10;
  fo.inversion = FrfInversion::Tikhonov;
  const InverseFir h = frf_inverse_fir(history(d), history(r), fo);
  for (int k = -10; k <= 10; ++k) EXPECT_TRUE(h.tap(k).allFinite());
  fo.kmax = 300;
  EXPECT_THROW(frf_inverse_fir(history(d), history(r), fo), std::invalid_argument);
  fo.kmax = 10;
  fo.segment_length = 8192;
  EXPECT_THROW(frf_inverse_fir(history(d), history(r), fo), std::invalid_argument);
}
