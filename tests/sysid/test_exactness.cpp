// The fast normal equations against the explicit regressor, the FFT filter against a direct sum,
// and the whole solver against dense normal equations built independently in numpy.

#include "plants.hpp"

#include "rigdrive/sysid/identify.hpp"
#include "rigdrive/sysid/lagged_gram.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

using namespace rigdrive;
using namespace rigdrive::sysid;
using namespace rigdrive::sysid::testing;

namespace {

double rel_err(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) { return (a - b).norm() / b.norm(); }

struct LagCase {
  int kmin, kmax;
  Eigen::Index l, m, n;
};

}  // namespace

class GramAgainstRegressor : public ::testing::TestWithParam<LagCase> {};

TEST_P(GramAgainstRegressor, MatchesExplicitProducts) {
  const LagCase c = GetParam();
  const Eigen::MatrixXd r = white_noise(c.l, c.m, 11);
  const Eigen::MatrixXd d = white_noise(c.l, c.n, 12);
  const NormalEquations ne = lagged_normal_equations(r, d, c.kmin, c.kmax);
  const Eigen::MatrixXd phi = explicit_regressor(r, c.kmin, c.kmax);
  EXPECT_LT(rel_err(ne.gram, phi.transpose() * phi), 1e-12);
  EXPECT_LT(rel_err(ne.cross, phi.transpose() * d), 1e-12);
  EXPECT_NEAR(ne.drive_energy, d.squaredNorm(), 1e-9 * d.squaredNorm());
  // Entry by entry too: an edge correction error hides in a norm when r is large.
  const Eigen::MatrixXd g = phi.transpose() * phi;
  EXPECT_LT((ne.gram - g).cwiseAbs().maxCoeff(), 1e-10 * g.cwiseAbs().maxCoeff());
}

INSTANTIATE_TEST_SUITE_P(Lags, GramAgainstRegressor,
                         ::testing::Values(LagCase{0, 0, 50, 1, 1}, LagCase{-5, 7, 200, 2, 2}, LagCase{3, 9, 120, 3, 1},
                                           LagCase{-9, -2, 120, 2, 3}, LagCase{-30, 30, 90, 2, 1},
                                           LagCase{-40, 45, 60, 1, 2},
                                           // long enough for several correlation segments
                                           LagCase{-10, 10, 3000, 2, 2}, LagCase{-3, 25, 5000, 3, 2}));

TEST(InverseFirApply, FftMatchesDirectSum) {
  const int kmin = -4, kmax = 6;
  std::vector<Eigen::MatrixXd> taps;
  for (int k = kmin; k <= kmax; ++k) taps.push_back(white_noise(2, 3, 100u + static_cast<unsigned>(k + 10)));
  const InverseFir model(kmin, taps, 50.0);
  const Eigen::MatrixXd a = white_noise(97, 3, 5);
  const Eigen::MatrixXd c = model.apply(a);
  Eigen::MatrixXd direct = Eigen::MatrixXd::Zero(97, 2);
  for (Eigen::Index k = 0; k < 97; ++k) {
    for (int i = kmin; i <= kmax; ++i) {
      if (k - i >= 0 && k - i < 97) direct.row(k) += (model.tap(i) * a.row(k - i).transpose()).transpose();
    }
  }
  EXPECT_LT(rel_err(c, direct), 1e-12);
  const signal::TimeHistory th = model.apply(history(a, 50.0));
  EXPECT_EQ(th.channels(), 2);
  EXPECT_THROW(model.apply(history(a, 40.0)), std::invalid_argument);
  EXPECT_THROW(model.apply(Eigen::MatrixXd::Zero(10, 2)), std::invalid_argument);
}

// ---- against numpy ---------------------------------------------------------------------------

namespace {

struct PyCase {
  const char* label;
  Eigen::Index n, m, l;
  IdentifyOptions options;
  std::string py_args;  // key=value pairs for dense_normal_equations.py (gamma and lags added)
};

Eigen::MatrixXd run_reference(const PyCase& c, const Eigen::MatrixXd& drive, const Eigen::MatrixXd& response,
                              double fs) {
  const auto dir = std::filesystem::path(::testing::TempDir()) / ("rigdrive_sysid_" + std::string(c.label));
  std::filesystem::create_directories(dir);
  const auto in = dir / "in.txt", out = dir / "out.txt";
  {
    std::ofstream f(in);
    f.precision(17);
    f << drive.rows() << " " << drive.cols() << " " << response.cols() << " " << fs << "\n";
    for (Eigen::Index k = 0; k < drive.rows(); ++k) {
      for (Eigen::Index j = 0; j < drive.cols(); ++j) f << drive(k, j) << " ";
      for (Eigen::Index j = 0; j < response.cols(); ++j) f << response(k, j) << " ";
      f << "\n";
    }
  }
  std::ostringstream cmd;
  cmd.precision(17);
  cmd << RIGDRIVE_SYSTEM_PYTHON << " " << RIGDRIVE_TEST_SCRIPTS_DIR << "/dense_normal_equations.py " << in << " "
      << out << " kmin=" << c.options.kmin << " kmax=" << c.options.kmax << " gamma=" << c.options.gamma << " "
      << c.py_args;
  if (std::system(cmd.str().c_str()) != 0) throw std::runtime_error("reference failed: " + cmd.str());
  const int r = c.options.kmax - c.options.kmin + 1;
  Eigen::MatrixXd ref(r, c.n * c.m);
  std::ifstream f(out);
  for (int p = 0; p < r; ++p) {
    for (Eigen::Index q = 0; q < c.n * c.m; ++q) f >> ref(p, q);
  }
  if (!f) throw std::runtime_error("reference output short: " + out.string());
  return ref;
}

IdentifyOptions opts(int kmin, int kmax, RegularizerKind kind, double gamma) {
  IdentifyOptions o;
  o.kmin = kmin;
  o.kmax = kmax;
  o.regularizer.kind = kind;
  o.gamma = gamma;
  return o;
}

}  // namespace

class AgainstNumpy : public ::testing::TestWithParam<PyCase> {};

TEST_P(AgainstNumpy, DenseNormalEquationsAgree) {
  const PyCase& c = GetParam();
  const double fs = 100.0;
  // Responses with their own units and sizes (scales 1e-3 and 50), coupled to the drives,
  // plus noise so that m > n responses are not linearly dependent.
  const Eigen::MatrixXd drive = white_noise(c.l, c.n, 21) * 3.0;
  Eigen::MatrixXd response = white_noise(c.l, c.m, 22) * 0.1;
  for (Eigen::Index j = 0; j < c.m; ++j) {
    const Eigen::Index src = j % c.n;
    for (Eigen::Index k = 2; k < c.l; ++k) {
      response(k, j) += drive(k, src) - 0.4 * drive(k - 1, src) + 0.2 * drive(k - 2, (src + 1) % c.n);
    }
    response.col(j) *= (j % 2 == 0) ? 1e-3 : 50.0;
  }
  const Identification id = identify_inverse_fir(history(drive, fs), history(response, fs), c.options);
  const Eigen::MatrixXd ref = run_reference(c, drive, response, fs);
  Eigen::MatrixXd ours(ref.rows(), ref.cols());
  for (int p = 0; p < id.model.taps(); ++p) {
    const Eigen::MatrixXd& t = id.model.tap(c.options.kmin + p);
    for (Eigen::Index d = 0; d < c.n; ++d) {
      for (Eigen::Index j = 0; j < c.m; ++j) ours(p, d * c.m + j) = t(d, j);
    }
  }
  EXPECT_LT(rel_err(ours, ref), 1e-8) << c.label;
}

namespace {
IdentifyOptions with_decay(IdentifyOptions o, double mu, double ks, double kc = 0.0) {
  o.regularizer.mu = mu;
  o.regularizer.settle_lag_ks = ks;
  o.regularizer.time_constant_kc = kc;
  return o;
}
IdentifyOptions with_band(IdentifyOptions o, double fl, double fu) {
  o.regularizer.f_low_hz = fl;
  o.regularizer.f_up_hz = fu;
  return o;
}
IdentifyOptions with_weights(IdentifyOptions o, double a, double b) {
  o.regularizer.weight_decay_a = a;
  o.regularizer.weight_band_b = b;
  return o;
}
}  // namespace

INSTANTIATE_TEST_SUITE_P(
    Cases, AgainstNumpy,
    ::testing::Values(
        PyCase{"plain_acausal", 2, 2, 600, opts(-5, 7, RegularizerKind::None, 0.0), "kind=none"},
        PyCase{"plain_more_responses", 2, 3, 500, opts(-4, 4, RegularizerKind::None, 0.0), "kind=none"},
        PyCase{"ridge_positive_kmin", 1, 2, 300, opts(2, 6, RegularizerKind::Ridge, 1.5), "kind=ridge"},
        PyCase{"decay_m_gt_n", 2, 3, 400, with_decay(opts(-6, 5, RegularizerKind::TimeDecay, 20.0), 0.1, 4.0),
               "kind=decay mu=0.1 ks=4"},
        PyCase{"band", 2, 2, 400, with_band(opts(-6, 6, RegularizerKind::Band, 50.0), 2.0, 30.0),
               "kind=band flow=2 fup=30"},
        PyCase{"combined_kc", 2, 4, 500,
               with_weights(with_band(with_decay(opts(-3, 8, RegularizerKind::Combined, 7.0), 0.1, 4.0, 3.5), 0.0,
                                      40.0),
                            0.5, 2.0),
               "kind=combined kc=3.5 flow=0 fup=40 a=0.5 b=2"}),
    [](const ::testing::TestParamInfo<PyCase>& tp) { return std::string(tp.param.label); });
